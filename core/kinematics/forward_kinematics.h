// Forward kinematics: one loop over the parent-index array.
#pragma once

#include "core/model/clip.h"

#include <Eigen/Core>
#include <vector>

namespace keypose {

// World positions (and rotations) of every joint of one pose.
struct Pose {
    std::vector<Eigen::Vector3d> positions;
    std::vector<Eigen::Matrix3d> rotations;
};

// Conventions (BVH): rotation channels compose intrinsically in file order,
// R_local = C · (R_ch1 R_ch2 R_ch3) · Cᵀ with C = Skeleton::axes[j]; position channels REPLACE the
// matching OFFSET component (so Bandai Namco's six-channel joints are not doubled);
// p_j = p_parent + R_parent · t_j, R_j = R_parent · R_local.
// `frameValues` points at one row of Motion::values (skeleton.channelCount() floats, rotations
// in degrees). `out` is resized as needed, so reusing it across frames does not allocate.
void computePose(const Skeleton& skeleton, const float* frameValues, Pose& out);

Pose poseAt(const Clip& clip, int frame);

// Every rotation zero, position channels equal to the offsets.
Pose restPose(const Skeleton& skeleton);

// The BVH channels Zrotation Yrotation Xrotation of a rotation: degrees (z, y, x) with
// R = Rz·Ry·Rx (at gimbal lock all on z), each moved by whole turns to lie nearest `previous`
// when `havePrevious`, so that a channel never jumps by 360° (the glTF and FBX readers).
Eigen::Vector3d zyxDegreesNear(const Eigen::Matrix3d& r, const Eigen::Vector3d& previous,
                               bool havePrevious);

}  // namespace keypose
