#include "core/kinematics/pose_descriptor.h"

#include "core/kinematics/upright.h"

#include <cmath>

namespace keypose {

Descriptor poseDescriptor(const Pose& pose, const RoleMap& roles, double height)
{
    // Upright first: every step below takes +Y as up (a signed permutation, exact).
    const Eigen::Matrix3d up = uprightRotation(roles.up);
    auto world = [&](int joint) -> Eigen::Vector3d { return up * pose.positions[joint]; };
    auto at = [&](Role r) { return world(roles.joints[static_cast<int>(r)]); };
    // Facing removed with a rotation about the vertical only (the body's lean is part of the
    // pose): shoulders and knees give the left→right direction even when one pair is twisted.
    const Eigen::Vector3d across
        = (at(Role::RShoulder) - at(Role::LShoulder)) + (at(Role::RKnee) - at(Role::LKnee));
    double c = 1, s = 0;
    const double horizontal = std::hypot(across.x(), across.z());
    if (horizontal > 1e-12) {
        c = across.x() / horizontal;
        s = across.z() / horizontal;
    }
    const Eigen::Vector3d root = world(roles.pelvis);
    const double scale = height > 0 ? 1.0 / height : 1.0;
    Descriptor d {};
    for (int r = 0; r < kRoleCount; ++r) {
        const Eigen::Vector3d p = world(roles.joints[r]) - root;
        // Rotation about Y taking (c, ·, s) to (1, ·, 0).
        d[3 * r + 0] = static_cast<float>((c * p.x() + s * p.z()) * scale);
        d[3 * r + 1] = static_cast<float>(p.y() * scale);
        d[3 * r + 2] = static_cast<float>((-s * p.x() + c * p.z()) * scale);
    }
    return d;
}

Descriptor mirrored(const Descriptor& d)
{
    // Roles come in left/right pairs (LShoulder, RShoulder, …) up to Neck and Head.
    Descriptor m {};
    for (int r = 0; r < kRoleCount; ++r) {
        const int from = r < static_cast<int>(Role::Neck) ? (r ^ 1) : r;
        m[3 * r + 0] = -d[3 * from + 0];
        m[3 * r + 1] = d[3 * from + 1];
        m[3 * r + 2] = d[3 * from + 2];
    }
    return m;
}

double descriptorDistance(const float* a, const float* b)
{
    float sum = 0;
    for (int i = 0; i < kDescriptorSize; ++i) {
        const float diff = a[i] - b[i];
        sum += diff * diff;
    }
    return std::sqrt(sum / kRoleCount);
}

} // namespace keypose
