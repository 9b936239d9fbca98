// Skeleton variants made from a real clip at test time (nothing of the clip is stored): renamed,
// mirrored, rotated to Z up, scaled, joints removed. Each edits the skeleton and the motion so
// that the world positions change exactly as stated (checked in test_roles_variants.cpp).
#pragma once

#include "core/model/clip.h"

#include <functional>
#include <string>
#include <vector>

namespace keypose::test {

// Every joint renamed by `rename(old name, joint index)`.
inline Clip renamed(Clip clip, const std::function<std::string(const std::string&, int)>& rename)
{
    for (int j = 0; j < clip.skeleton.jointCount(); ++j)
        clip.skeleton.names[j] = rename(clip.skeleton.names[j], j);
    return clip;
}

// World positions mirrored in x (x -> -x): offsets and Xposition negated, Y and Z rotations
// negated (M R M with M = diag(-1, 1, 1)). Names are kept.
inline Clip mirroredX(Clip clip)
{
    Skeleton& s = clip.skeleton;
    for (int j = 0; j < s.jointCount(); ++j) {
        s.offsets[j].x() = -s.offsets[j].x();
        for (size_t c = 0; c < s.channels[j].size(); ++c) {
            const Channel ch = s.channels[j][c];
            if (ch == Channel::Xposition || ch == Channel::Yrotation || ch == Channel::Zrotation)
                clip.motion.values.col(s.firstChannel[j] + static_cast<int>(c)) *= -1.0f;
        }
    }
    return clip;
}

// World positions rotated by Q = +90° about X (Y up becomes Z up): p' = (x, -z, y). Offsets and
// positions map by Q; local rotations are conjugated, Q Ry(b) Qᵀ = Rz(b), Q Rz(c) Qᵀ = Ry(-c).
inline Clip rotatedToZUp(Clip clip)
{
    Skeleton& s = clip.skeleton;
    for (int j = 0; j < s.jointCount(); ++j) {
        const Eigen::Vector3d o = s.offsets[j];
        s.offsets[j] = Eigen::Vector3d(o.x(), -o.z(), o.y());
        for (size_t c = 0; c < s.channels[j].size(); ++c) {
            Channel& ch = s.channels[j][c];
            auto col = clip.motion.values.col(s.firstChannel[j] + static_cast<int>(c));
            switch (ch) {
            case Channel::Yposition: ch = Channel::Zposition; break;
            case Channel::Zposition: ch = Channel::Yposition; col *= -1.0f; break;
            case Channel::Yrotation: ch = Channel::Zrotation; break;
            case Channel::Zrotation: ch = Channel::Yrotation; col *= -1.0f; break;
            default: break;
            }
        }
    }
    return clip;
}

// Every length times `k` (offsets and position channels).
inline Clip scaled(Clip clip, double k)
{
    Skeleton& s = clip.skeleton;
    for (int j = 0; j < s.jointCount(); ++j) {
        s.offsets[j] *= k;
        for (size_t c = 0; c < s.channels[j].size(); ++c)
            if (!isRotation(s.channels[j][c]))
                clip.motion.values.col(s.firstChannel[j] + static_cast<int>(c)) *= static_cast<float>(k);
    }
    return clip;
}

// The joints with drop[j] removed with their channels; a kept joint under removed ones hangs
// from the nearest kept ancestor with the removed offsets added (exact in the rest pose).
inline Clip withoutJoints(const Clip& clip, const std::vector<bool>& drop)
{
    const Skeleton& s = clip.skeleton;
    Clip out = clip;
    out.skeleton = Skeleton{};
    std::vector<int> newIndex(s.jointCount(), -1);
    std::vector<int> columns;
    for (int j = 0; j < s.jointCount(); ++j) {
        if (drop[j])
            continue;
        Eigen::Vector3d offset = s.offsets[j];
        int p = s.parents[j];
        for (; p >= 0 && drop[p]; p = s.parents[p])
            offset += s.offsets[p];
        for (size_t c = 0; c < s.channels[j].size(); ++c)
            columns.push_back(s.firstChannel[j] + static_cast<int>(c));
        newIndex[j] = out.skeleton.addJoint(s.names[j], p >= 0 ? newIndex[p] : -1, offset,
                                            s.channels[j], s.endSite[j]);
        out.skeleton.axes.back() = s.axes[j];
    }
    out.motion.values.resize(clip.motion.frameCount(), static_cast<Eigen::Index>(columns.size()));
    for (size_t c = 0; c < columns.size(); ++c)
        out.motion.values.col(static_cast<Eigen::Index>(c)) = clip.motion.values.col(columns[c]);
    return out;
}

// Every strict descendant of the joints named in `tops`.
inline std::vector<bool> descendantsOf(const Skeleton& s, const std::vector<std::string>& tops)
{
    std::vector<bool> out(s.jointCount(), false);
    for (int j = 0; j < s.jointCount(); ++j) {
        const int p = s.parents[j];
        if (p < 0)
            continue;
        out[j] = out[p] || std::find(tops.begin(), tops.end(), s.names[p]) != tops.end();
    }
    return out;
}

}  // namespace keypose::test

namespace keypose::test {

// An End Site appended under `parent` at `offset` (as a file whose hand ends in one).
inline Clip withEndSite(Clip clip, const std::string& parent, const Eigen::Vector3d& offset)
{
    const int p = clip.skeleton.find(parent);
    clip.skeleton.addJoint(parent + "_End", p, offset, {}, true);
    return clip;
}

// Offset of joint `j` from its ancestor `a` in the rest pose, in `a`'s frame (all rotations 0).
inline Eigen::Vector3d restOffsetFrom(const Skeleton& s, int a, int j)
{
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; j >= 0 && j != a; j = s.parents[j])
        sum += s.offsets[j];
    return sum;
}

}  // namespace keypose::test
