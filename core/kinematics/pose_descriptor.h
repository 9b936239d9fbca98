// Pose descriptors for "find similar poses" (docs/library.md) and the alignment of clips
// (docs/method.md): the 16 principal joints relative to the root, facing direction removed, in
// body heights; comparable across skeleton layouts.
#pragma once

#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"

#include <array>

namespace keypose {

constexpr int kDescriptorSize = 3 * kRoleCount;
using Descriptor = std::array<float, kDescriptorSize>;

// World pose → descriptor: p_j − p_root turned upright (the rest pose's up axis, `roles.up`, to
// +Y; a Z-up rig and its Y-up twin give the same descriptor), then rotated about the vertical so
// that the left→right axis (shoulders + knees, projected on the floor) is +X, divided by `height`.
Descriptor poseDescriptor(const Pose& pose, const RoleMap& roles, double height);
// The same pose mirrored left↔right: roles swapped, X negated.
Descriptor mirrored(const Descriptor& d);
// Root-mean-square joint distance, body heights.
double descriptorDistance(const float* a, const float* b);

} // namespace keypose
