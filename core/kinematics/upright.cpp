#include "core/kinematics/upright.h"

#include "core/kinematics/joint_roles.h"

#include <Eigen/Geometry>
#include <cmath>
#include <utility>

namespace keypose {

Eigen::Matrix3d uprightRotation(const UpAxis& up)
{
    const Eigen::Vector3d from = up.vector();
    const Eigen::Vector3d to = Eigen::Vector3d::UnitY();
    Eigen::Matrix3d r;
    if (from.dot(to) < -0.5)  // upside down: half a turn about X
        r = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    else
        r = Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
    return r.array().round().matrix();  // an exact signed permutation
}

Clip uprightClip(const Clip& clip, const UpAxis& up)
{
    const Eigen::Matrix3d p = uprightRotation(up);
    if (p.isIdentity())
        return clip;
    Clip out = clip;
    Skeleton& s = out.skeleton;
    // P e_a = sign · e_b: an axis-a channel becomes an axis-b channel times sign. Positions
    // p' = P p; rotations P R_a(θ) Pᵀ = R_{P e_a}(θ) = R_b(sign · θ).
    auto image = [&](int a, int& b, float& sign) {
        for (b = 0; b < 3; ++b)
            if (p(b, a) != 0.0) {
                sign = static_cast<float>(p(b, a));
                return;
            }
    };
    for (int j = 0; j < s.jointCount(); ++j) {
        s.offsets[j] = p * s.offsets[j];
        s.axes[j] = p * s.axes[j] * p.transpose();
        for (size_t c = 0; c < s.channels[j].size(); ++c) {
            Channel& ch = s.channels[j][c];
            int b = 0;
            float sign = 1.0f;
            image(axisOf(ch), b, sign);
            ch = static_cast<Channel>((isRotation(ch) ? 3 : 0) + b);
            if (sign < 0)
                out.motion.values.col(s.firstChannel[j] + static_cast<int>(c)) *= -1.0f;
        }
    }
    return out;
}

Clip uprightForDrawing(Clip clip)
{
    const UpAxis up = findRoles(clip.skeleton).up;
    return uprightForDrawing(std::move(clip), up);
}

Clip uprightForDrawing(Clip clip, const UpAxis& up)
{
    if (up.axis == 1 && up.sign == 1)
        return clip;
    return uprightClip(clip, up);
}

}  // namespace keypose
