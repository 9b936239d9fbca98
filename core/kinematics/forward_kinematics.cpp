#include "core/kinematics/forward_kinematics.h"

#include <cmath>
#include <stdexcept>

namespace keypose {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Right-handed rotation by `deg` degrees about axis 0/1/2 (X/Y/Z), as bvh.py's _axis_rot.
Eigen::Matrix3d axisRotation(int axis, double deg)
{
    const double a = deg * kDegToRad;
    const double c = std::cos(a), s = std::sin(a);
    Eigen::Matrix3d r;
    switch (axis) {
    case 0:
        r << 1, 0, 0, 0, c, -s, 0, s, c;
        break;
    case 1:
        r << c, 0, s, 0, 1, 0, -s, 0, c;
        break;
    default:
        r << c, -s, 0, s, c, 0, 0, 0, 1;
        break;
    }
    return r;
}

bool isIdentity(const Eigen::Matrix3d& m)
{
    return m == Eigen::Matrix3d::Identity();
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
        Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
        bool rotated = false;
        const float* v = frameValues + skeleton.firstChannel[j];
        const auto& chans = skeleton.channels[j];
        for (std::size_t k = 0; k < chans.size(); ++k) {
            const Channel c = chans[k];
            if (isRotation(c)) {
                // Intrinsic composition in file order: R = R_ch1 · R_ch2 · R_ch3.
                r = rotated ? Eigen::Matrix3d(r * axisRotation(axisOf(c), v[k]))
                            : axisRotation(axisOf(c), v[k]);
                rotated = true;
            } else {
                // Position channels replace the OFFSET component (Bandai Namco: 6 channels
                // everywhere, equal to the offsets at rest).
                t[axisOf(c)] = v[k];
            }
        }
        // ASF: the rotation acts in the bone's axis frame, R_local = C · M · Cᵀ.
        if (rotated && !isIdentity(skeleton.axes[j]))
            r = skeleton.axes[j] * r * skeleton.axes[j].transpose();
        const int p = skeleton.parents[j];
        if (p < 0) {
            out.positions[j] = t;
            out.rotations[j] = r;
        } else {
            out.positions[j] = out.positions[p] + out.rotations[p] * t;
            out.rotations[j] = out.rotations[p] * r;
        }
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

}  // namespace keypose
