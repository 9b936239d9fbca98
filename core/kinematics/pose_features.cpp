#include "core/kinematics/pose_features.h"

#include "core/kinematics/batch_trig.h"
#include "core/kinematics/block_kinematics.h"
#include "core/kinematics/forward_kinematics.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>

namespace keypose {
namespace {

// Joints whose positions the method needs: the 16 principal joints, the pelvis, and their
// ancestors (FK of a joint needs its parent chain). Fingers, eyes, thumbs are skipped.
std::vector<bool> neededJoints(const Skeleton& skeleton, const RoleMap& roles)
{
    std::vector<bool> needed(skeleton.jointCount(), false);
    auto mark = [&](int j) {
        for (; j >= 0 && !needed[j]; j = skeleton.parents[j])
            needed[j] = true;
    };
    for (int j : roles.featureJoints)
        mark(j);
    mark(roles.pelvis);
    return needed;
}

}  // namespace

double restExtent(const Skeleton& skeleton)
{
    if (skeleton.jointCount() == 0)
        return 0.0;
    const Pose rest = restPose(skeleton);
    Eigen::AlignedBox3d box;
    for (const auto& p : rest.positions)
        box.extend(p);
    return box.sizes().maxCoeff();
}

double restBodyHeight(const Skeleton& skeleton, const RoleMap& roles)
{
    if (roles.generic) {
        // Generic mode (docs/method.md): the rest pose's largest extent; a rest pose of
        // coincident joints falls back to the longest chain from the root.
        const double e = restExtent(skeleton);
        if (e > 0)
            return e;
        double longest = 0;
        std::vector<double> path(skeleton.jointCount(), 0.0);
        for (int j = 1; j < skeleton.jointCount(); ++j) {
            path[j] = path[skeleton.parents[j]] + skeleton.offsets[j].norm();
            longest = std::max(longest, path[j]);
        }
        return longest > 0 ? longest : 1.0;
    }
    // Feet to head top in the rest pose along its up axis (the reference's rest_height): top = highest point
    // of the head's subtree (its End Site, or the eyes' in the Daz layout), bottom = lowest point
    // of the ankles' subtrees. A rest pose that is not upright (Bandai Namco bones lie along
    // local X) falls back to the skeleton path length head top → pelvis → foot end.
    const Pose rest = restPose(skeleton);
    const int n = skeleton.jointCount();
    auto subtree = [&](int root) {
        std::vector<int> out;
        for (int j = root; j < n; ++j) {
            int a = j;
            while (a >= 0 && a != root)
                a = skeleton.parents[a];
            if (a == root)
                out.push_back(j);
        }
        return out;
    };
    const std::vector<int> top = subtree(roles.joints[static_cast<int>(Role::Head)]);
    std::vector<int> low = subtree(roles.joints[static_cast<int>(Role::LAnkle)]);
    const std::vector<int> lowR = subtree(roles.joints[static_cast<int>(Role::RAnkle)]);
    low.insert(low.end(), lowR.begin(), lowR.end());

    auto pathLength = [&](int j) {
        double len = 0;
        for (; j > 0; j = skeleton.parents[j])
            len += skeleton.offsets[j].norm();
        return len;
    };
    // Upright: the head's subtree reaches above the pelvis, and the feet below it, by at least
    // half of the bone length in between. (The reference tests the rest pose's vertical extent
    // against its widest one; Bandai Namco's rest pose passes that test lying along X and gives
    // 6 cm for a 170 cm actor. Keyposes do not depend on the scale, speeds in heights/s do.)
    const int pelvis = roles.pelvis;
    const Eigen::Vector3d up = roles.up.vector();
    auto height = [&](int j) { return rest.positions[j].dot(up); };
    const double pelvisY = height(pelvis);
    double topY = -1e300, lowY = 1e300;
    int topJoint = top.front(), lowJoint = low.front();
    for (int j : top)
        if (height(j) > topY) {
            topY = height(j);
            topJoint = j;
        }
    for (int j : low)
        if (height(j) < lowY) {
            lowY = height(j);
            lowJoint = j;
        }
    const double upper = pathLength(topJoint) - pathLength(pelvis);
    const double lower = pathLength(lowJoint) - pathLength(pelvis);
    if (topY - pelvisY > 0.5 * upper && pelvisY - lowY > 0.5 * lower)
        return topY - lowY;
    double topLen = 0, lowLen = 0;
    for (int j : top)
        topLen = std::max(topLen, pathLength(j));
    for (int j : low)
        lowLen = std::max(lowLen, pathLength(j));
    return topLen + lowLen - 2 * pathLength(roles.pelvis);
}

Eigen::MatrixXd principalJointSeries(const Clip& clip, const RoleMap& roles, int first, int last,
                                     double height)
{
    const int n = last - first + 1;
    const int width = 3 * static_cast<int>(roles.featureJoints.size());
    Eigen::MatrixXd series(n, width);
    const std::vector<bool> needed = neededJoints(clip.skeleton, roles);
    // FK only over the joints the method needs: a skeleton restricted to them keeps the
    // parent-before-child order, so FK (computeBlockPoses) runs unchanged on it.
    // A leaf of the reduced skeleton (a toe, a finger, the head) needs its position only, which
    // its own rotation does not change: its rotation channels are left out (exact, and a third
    // fewer sin/cos). The pelvis keeps its rotation: positions are expressed in its frame.
    std::vector<bool> hasNeededChild(clip.skeleton.jointCount(), false);
    for (int j = 0; j < clip.skeleton.jointCount(); ++j)
        if (needed[j] && clip.skeleton.parents[j] >= 0)
            hasNeededChild[clip.skeleton.parents[j]] = true;
    Skeleton reduced;
    std::vector<int> newIndex(clip.skeleton.jointCount(), -1);
    std::vector<int> columns;  // source column of each reduced channel
    for (int j = 0; j < clip.skeleton.jointCount(); ++j) {
        if (!needed[j])
            continue;
        const bool keepRotation = hasNeededChild[j] || j == roles.pelvis;
        std::vector<Channel> channels;
        for (size_t c = 0; c < clip.skeleton.channels[j].size(); ++c) {
            const Channel ch = clip.skeleton.channels[j][c];
            if (keepRotation || !isRotation(ch)) {
                channels.push_back(ch);
                columns.push_back(clip.skeleton.firstChannel[j] + static_cast<int>(c));
            }
        }
        const int parent = clip.skeleton.parents[j] >= 0 ? newIndex[clip.skeleton.parents[j]] : -1;
        newIndex[j] = reduced.addJoint(clip.skeleton.names[j], parent, clip.skeleton.offsets[j],
                                       std::move(channels), clip.skeleton.endSite[j]);
        reduced.axes.back() = clip.skeleton.axes[j];
    }
    // No joint with an axis frame (every BVH): FK then skips its per-joint identity test; the
    // identity path is the same arithmetic.
    if (std::all_of(reduced.axes.begin(), reduced.axes.end(),
                    [](const Eigen::Matrix3d& a) { return a == Eigen::Matrix3d::Identity(); }))
        reduced.axes.clear();
    RoleMap local;
    for (int j : roles.featureJoints)
        local.featureJoints.push_back(newIndex[j]);
    local.pelvis = newIndex[roles.pelvis];

    const double scale = height > 0 ? 1.0 / height : 1.0;
    // Frames in blocks (docs/method.md, "Speed of step 1"): a block's channels gathered channel
    // by channel, their sin / cos in one vectorised pass (batch_trig), FK as loops over the
    // block's frames (block_kinematics), then Eq. 1 the same way. A block bounds the buffers on an
    // hour-long clip; 128 frames keep them (~300 KB for a CMU skeleton) in the L2 cache.
    constexpr int kBlock = 128;
    const int channelCount = static_cast<int>(columns.size());
    std::vector<float> values(static_cast<std::size_t>(kBlock) * channelCount);
    std::vector<double> sines(values.size()), cosines(values.size());
    BlockPoses poses;
    std::vector<double> local3(3 * kBlock);
    for (int b = 0; b < n; b += kBlock) {
        const int m = std::min(kBlock, n - b);
        for (int i = 0; i < m; ++i) {
            const float* src = clip.motion.values.row(first + b + i).data();
            for (int c = 0; c < channelCount; ++c)
                values[static_cast<std::size_t>(c) * kBlock + i] = src[columns[c]];
        }
        // Whole block capacity (a short last block's tail is stale but finite: never read).
        sinCosDegrees(values.data(), values.size(), sines.data(), cosines.data());
        computeBlockPoses(reduced, values.data(), cosines.data(), sines.data(), m, kBlock, poses);
        // Eq. 1: R_rootᵀ (p − root_pos), over the height.
        const int root = local.pelvis;
        for (std::size_t r = 0; r < local.featureJoints.size(); ++r) {
            const int f = local.featureJoints[r];
            for (int a = 0; a < 3; ++a) {
                const double* r0 = poses.rotation(root, a);
                const double* r1 = poses.rotation(root, 3 + a);
                const double* r2 = poses.rotation(root, 6 + a);
                const double* d0 = poses.position(f, 0);
                const double* d1 = poses.position(f, 1);
                const double* d2 = poses.position(f, 2);
                const double* o0 = poses.position(root, 0);
                const double* o1 = poses.position(root, 1);
                const double* o2 = poses.position(root, 2);
                double* dst = local3.data() + static_cast<std::size_t>(a) * kBlock;
                for (int i = 0; i < m; ++i)
                    dst[i] = (r0[i] * (d0[i] - o0[i]) + r1[i] * (d1[i] - o1[i]) +
                              r2[i] * (d2[i] - o2[i])) *
                             scale;
            }
            for (int a = 0; a < 3; ++a)
                for (int i = 0; i < m; ++i)
                    series(b + i, 3 * static_cast<int>(r) + a) = local3[a * kBlock + i];
        }
    }
    return series;
}

}  // namespace keypose
