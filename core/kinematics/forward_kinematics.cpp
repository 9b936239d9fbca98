#include "core/kinematics/forward_kinematics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace keypose {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool isIdentity(const Eigen::Matrix3d& m)
{
    return m == Eigen::Matrix3d::Identity();
}

// m ← m · R_axis(deg): a right-multiplication by an axis rotation mixes two columns only
// (12 flops instead of a 3×3 product's 45).
inline void rotateColumns(Eigen::Matrix3d& m, int axis, double deg)
{
    const double a = deg * kDegToRad;
    const double c = std::cos(a), s = std::sin(a);
    // Rx: (c1, c2) ← (c·c1 + s·c2, −s·c1 + c·c2); Ry: (c0, c2) ← (c·c0 − s·c2, s·c0 + c·c2);
    // Rz: (c0, c1) ← (c·c0 + s·c1, −s·c0 + c·c1).
    const int p = axis == 0 ? 1 : 0;
    const int q = axis == 2 ? 1 : 2;
    const double sign = axis == 1 ? -1.0 : 1.0;
    const Eigen::Vector3d cp = m.col(p), cq = m.col(q);
    m.col(p) = c * cp + sign * s * cq;
    m.col(q) = -sign * s * cp + c * cq;
}

}  // namespace

void computePose(const Skeleton& skeleton, const float* frameValues, Pose& out)
{
    const int n = skeleton.jointCount();
    if (static_cast<int>(out.positions.size()) != n)
        out.positions.resize(n);
    if (static_cast<int>(out.rotations.size()) != n)
        out.rotations.resize(n);
    for (int j = 0; j < n; ++j) {
        Eigen::Vector3d t = skeleton.offsets[j];
        const float* v = frameValues + skeleton.firstChannel[j];
        const auto& chans = skeleton.channels[j];
        const int p = skeleton.parents[j];
        // Guarded: a Skeleton assembled by hand may leave `axes` empty (identity).
        const bool axisFrame =
            j < static_cast<int>(skeleton.axes.size()) && !isIdentity(skeleton.axes[j]);
        // BVH: R_j = R_parent · R_ch1 · R_ch2 · R_ch3 (intrinsic, file order), composed column-wise
        // on the parent's rotation. ASF: R_local = C · M · Cᵀ, composed as full products.
        Eigen::Matrix3d r = (p < 0 || axisFrame) ? Eigen::Matrix3d::Identity() : out.rotations[p];
        bool rotated = false;
        for (std::size_t k = 0; k < chans.size(); ++k) {
            const Channel c = chans[k];
            if (isRotation(c)) {
                rotateColumns(r, axisOf(c), v[k]);
                rotated = true;
            } else {
                // Position channels replace the OFFSET component (Bandai Namco: 6 channels
                // everywhere, equal to the offsets at rest).
                t[axisOf(c)] = v[k];
            }
        }
        if (axisFrame) {
            if (rotated)
                r = skeleton.axes[j] * r * skeleton.axes[j].transpose();
            if (p >= 0)
                r = out.rotations[p] * r;
        }
        if (p < 0) {
            out.positions[j] = t;
        } else {
            out.positions[j] = out.positions[p] + out.rotations[p] * t;
        }
        out.rotations[j] = r;
    }
}

Pose poseAt(const Clip& clip, int frame)
{
    if (frame < 0 || frame >= clip.motion.frameCount())
        throw std::out_of_range("poseAt: frame " + std::to_string(frame) + " outside 0.." +
                                std::to_string(clip.motion.frameCount() - 1));
    Pose pose;
    computePose(clip.skeleton, clip.motion.values.data() + static_cast<Eigen::Index>(frame) *
                                                               clip.motion.values.cols(),
                pose);
    return pose;
}

Pose restPose(const Skeleton& skeleton)
{
    // Rotations zero; position channels equal to the offsets, so the rest pose is the OFFSETs.
    std::vector<float> values(static_cast<std::size_t>(skeleton.channelCount()), 0.0f);
    for (int j = 0; j < skeleton.jointCount(); ++j)
        for (std::size_t k = 0; k < skeleton.channels[j].size(); ++k) {
            const Channel c = skeleton.channels[j][k];
            if (!isRotation(c))
                values[skeleton.firstChannel[j] + k] =
                    static_cast<float>(skeleton.offsets[j][axisOf(c)]);
        }
    Pose pose;
    computePose(skeleton, values.data(), pose);
    // Position channels went through float; put the exact offsets back by recomputing with them.
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const int p = skeleton.parents[j];
        const Eigen::Vector3d t = skeleton.offsets[j];
        pose.positions[j] = p < 0 ? t : Eigen::Vector3d(pose.positions[p] + pose.rotations[p] * t);
    }
    return pose;
}

Eigen::Vector3d zyxDegreesNear(const Eigen::Matrix3d& r, const Eigen::Vector3d& previous,
                               bool havePrevious)
{
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    const double sy = std::clamp(-r(2, 0), -1.0, 1.0);
    const double y = std::asin(sy);
    double z, x;
    if (std::abs(sy) < 0.9999999) {
        z = std::atan2(r(1, 0), r(0, 0));
        x = std::atan2(r(2, 1), r(2, 2));
    } else { // gimbal lock: put it all on z
        z = std::atan2(-r(0, 1), r(1, 1));
        x = 0;
    }
    Eigen::Vector3d out(z * kDeg, y * kDeg, x * kDeg);
    if (havePrevious)
        for (int i = 0; i < 3; ++i)
            out[i] += 360.0 * std::round((previous[i] - out[i]) / 360.0);
    return out;
}

}  // namespace keypose
