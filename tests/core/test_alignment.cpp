// Clips aligned on their keyposes (issue 19; core/keypose/alignment.h). The DP on hand-worked
// cost matrices, then real clips: a clip against itself stretched to 1.5x, against its mirror,
// two subjects' walks strike to strike (the leading foot checked by forward kinematics), unequal
// keypose counts.
#include "core/formats/bvh.h"
#include "core/keypose/alignment.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

namespace keypose {
namespace {

using Pairs = std::vector<std::pair<int, int>>;

TEST(Alignment, HandWorkedSequences)
{
    // Diagonal of cheap matches: all matched.
    EXPECT_EQ(matchSequences({ { 0.0, 1.0 }, { 1.0, 0.0 } }, 0.5), (Pairs { { 0, 0 }, { 1, 1 } }));
    // A's middle keypose has no partner: skipping it (0.5) beats matching it (0.9 + ...).
    //      B0   B1
    // A0  0.0  0.9
    // A1  0.9  0.9
    // A2  0.9  0.0
    double total = 0;
    EXPECT_EQ(matchSequences({ { 0.0, 0.9 }, { 0.9, 0.9 }, { 0.9, 0.0 } }, 0.5, &total),
        (Pairs { { 0, 0 }, { 2, 1 } }));
    EXPECT_DOUBLE_EQ(total, 0.5);
    // Too far apart to match at all: two gaps (2 x 0.3) cost less than 0.7.
    EXPECT_TRUE(matchSequences({ { 0.7 } }, 0.3, &total).empty());
    EXPECT_DOUBLE_EQ(total, 0.6);
    // One-to-one: B's single keypose goes to the nearer of A's two, never to both.
    EXPECT_EQ(matchSequences({ { 0.2 }, { 0.1 } }, 0.5), (Pairs { { 1, 0 } }));
    EXPECT_TRUE(matchSequences({}, 0.5).empty());
}

TEST(Alignment, TimeMapIsPiecewiseLinearAndInvertible)
{
    TimeMap m;
    m.knots = { { 1.0, 2.0 }, { 3.0, 3.0 } };
    EXPECT_DOUBLE_EQ(m.toCommon(2.0), 2.5);
    EXPECT_DOUBLE_EQ(m.toCommon(0.0), 1.0); // slope 1 before the first knot
    EXPECT_DOUBLE_EQ(m.toCommon(5.0), 5.0); // and after the last
    for (double t : { -1.0, 0.5, 1.0, 1.7, 2.9, 3.0, 4.2 })
        EXPECT_NEAR(m.fromCommon(m.toCommon(t)), t, 1e-12) << t;
    EXPECT_DOUBLE_EQ(TimeMap {}.toCommon(1.25), 1.25);
}

// The clip played 1.5x slower: each new frame interpolated between its two neighbours (rotation
// channels along the shorter way round, so a ±180° wrap does not spin).
Clip stretched(const Clip& clip, double factor)
{
    const int n = clip.motion.frameCount();
    const int m = int(std::floor((n - 1) * factor)) + 1;
    Clip out = clip;
    out.motion.values.resize(m, clip.motion.values.cols());
    std::vector<bool> rotation(size_t(clip.motion.values.cols()), false);
    for (int j = 0; j < clip.skeleton.jointCount(); ++j)
        for (size_t k = 0; k < clip.skeleton.channels[j].size(); ++k)
            rotation[size_t(clip.skeleton.firstChannel[j]) + k]
                = isRotation(clip.skeleton.channels[j][k]);
    for (int r = 0; r < m; ++r) {
        const double src = r / factor;
        const int a = std::min(int(src), n - 1);
        const int b = std::min(a + 1, n - 1);
        const double u = src - a;
        for (int c = 0; c < clip.motion.values.cols(); ++c) {
            const double va = clip.motion.values(a, c);
            double vb = clip.motion.values(b, c);
            if (rotation[size_t(c)])
                vb = va + std::remainder(vb - va, 360.0);
            out.motion.values(r, c) = float(va + u * (vb - va));
        }
    }
    return out;
}

// Left and right swapped exactly, for any skeleton: the world mirrored in x (offsets x → −x; a
// rotation R → MRM with M = diag(−1, 1, 1), i.e. the Y and Z rotation channels negated, the X
// position negated) and the joints' Left/Right names exchanged so the sides follow the mirror.
Clip mirroredAnySkeleton(const Clip& clip)
{
    Clip out = clip;
    for (auto& o : out.skeleton.offsets)
        o.x() = -o.x();
    for (int j = 0; j < out.skeleton.jointCount(); ++j) {
        for (size_t k = 0; k < out.skeleton.channels[j].size(); ++k) {
            const Channel ch = out.skeleton.channels[j][k];
            if (ch == Channel::Xposition || ch == Channel::Yrotation || ch == Channel::Zrotation)
                out.motion.values.col(out.skeleton.firstChannel[j] + int(k)) *= -1.0f;
        }
        std::string& name = out.skeleton.names[j];
        if (auto p = name.find("Left"); p != std::string::npos)
            name.replace(p, 4, "Right");
        else if (auto q = name.find("Right"); q != std::string::npos)
            name.replace(q, 5, "Left");
        else if (name.size() > 1 && std::string("LRlr").find(name[0]) != std::string::npos
            && std::isupper(static_cast<unsigned char>(name[1])))
            name[0] = name[0] == 'L' ? 'R' : name[0] == 'R' ? 'L' : name[0] == 'l' ? 'r' : 'l';
            // LHipJoint, rShldr

    }
    return out;
}

AlignedClip prepared(const Clip& clip, Analysis* analysisOut = nullptr)
{
    const Analysis a = analyze(clip, Params {});
    if (analysisOut)
        *analysisOut = a;
    return alignedClip(clip, a.roles, a.keyposes);
}

// Every keypose of every clip appears in exactly one row, and rows keep each clip's time order.
void expectRowsPartitionTheKeyposes(const Alignment& a, const std::vector<AlignedClip>& clips)
{
    for (size_t c = 0; c < clips.size(); ++c) {
        std::vector<int> seen;
        for (const auto& row : a.rows)
            if (row[c] >= 0)
                seen.push_back(row[c]);
        EXPECT_EQ(seen, clips[c].frames) << "clip " << c;
    }
}

TEST(Alignment, AClipMatchesItselfStretchedToOneAndAHalfTimesItsLength)
{
    for (const char* name : { "bvh/07_01.bvh", "bvh/12_01.bvh", "bvh/131_03.bvh", "bvh/02_01.bvh" }) {
        KEYPOSE_REQUIRE_MOCAP(name, path);
        SCOPED_TRACE(name);
        const Clip clip = loadBvh(path.string());
        const AlignedClip a = prepared(clip);
        const AlignedClip b = prepared(stretched(clip, 1.5));
        const Alignment al = alignClips({ a, b });
        expectRowsPartitionTheKeyposes(al, { a, b });
        int twins = 0;
        for (int f : a.frames) {
            // The stretched clip's keypose at this one's place, if its analysis found one.
            int twin = -1;
            for (int g : b.frames)
                if (std::abs(g - 1.5 * f) <= 2.0)
                    twin = g;
            if (twin < 0)
                continue;
            ++twins;
            int partner = -2;
            for (const auto& row : al.rows)
                if (row[0] == f)
                    partner = row[1];
            EXPECT_EQ(partner, twin) << "keypose " << f;
        }
        EXPECT_GE(twins, int(std::ceil(0.75 * a.frames.size())))
            << "the stretched clip's analysis should find most keyposes again";
    }
}

TEST(Alignment, AClipMatchesItsMirrorOnlyWhenMirroringIsAllowed)
{
    for (const char* name : { "bvh/07_01.bvh", "bvh/13_10.bvh", "bvh/94_01.bvh" }) {
        KEYPOSE_REQUIRE_MOCAP(name, path);
        SCOPED_TRACE(name);
        const Clip clip = loadBvh(path.string());
        const AlignedClip a = prepared(clip);
        const AlignedClip m = prepared(mirroredAnySkeleton(clip));
        // The speed is the same in a mirror: the same keyposes.
        ASSERT_EQ(m.frames, a.frames);
        AlignOptions mirror;
        mirror.mirror = true;
        const Alignment with = alignClips({ a, m }, mirror);
        EXPECT_TRUE(with.mirrored[1]);
        EXPECT_EQ(with.matched, int(a.frames.size()));
        for (const auto& row : with.rows)
            EXPECT_EQ(row[0], row[1]);
        EXPECT_LT(with.meanDistance, 1e-3);
        const Alignment without = alignClips({ a, m });
        EXPECT_FALSE(without.mirrored[1]);
        // As poses, a pose and its mirror image differ: no keypose meets its own mirror at
        // the mirrored alignment's distance.
        for (double d : without.distances)
            EXPECT_GT(d, 0.01);
        EXPECT_GT(without.meanDistance, 20 * with.meanDistance + 0.01);
    }
}

// Which foot is ahead of the pelvis along the walk's direction of travel: +1 left, -1 right.
int leadingFoot(const Clip& clip, const RoleMap& roles, int frame)
{
    Pose p0, p1, p;
    const int n = clip.motion.frameCount();
    computePose(clip.skeleton, clip.motion.values.row(std::max(0, frame - 15)).data(), p0);
    computePose(clip.skeleton, clip.motion.values.row(std::min(n - 1, frame + 15)).data(), p1);
    computePose(clip.skeleton, clip.motion.values.row(frame).data(), p);
    Eigen::Vector3d travel = p1.positions[roles.pelvis] - p0.positions[roles.pelvis];
    const Eigen::Vector3d& pelvis = p.positions[roles.pelvis];
    const double l = (p.positions[roles.joints[int(Role::LAnkle)]] - pelvis).dot(travel);
    const double r = (p.positions[roles.joints[int(Role::RAnkle)]] - pelvis).dot(travel);
    return l > r ? 1 : -1;
}

TEST(Alignment, TwoSubjectsWalksMatchStrikeToStrike)
{
    const std::vector<std::pair<const char*, const char*>> walks
        = { { "07_01", "08_01" }, { "07_01", "02_01" }, { "02_01", "08_01" } };
    for (const auto& [x, y] : walks) {
        KEYPOSE_REQUIRE_MOCAP(std::string("bvh/") + x + ".bvh", px);
        KEYPOSE_REQUIRE_MOCAP(std::string("bvh/") + y + ".bvh", py);
        SCOPED_TRACE(std::string(x) + " / " + y);
        const Clip cx = loadBvh(px.string());
        const Clip cy = loadBvh(py.string());
        Analysis ax, ay;
        const AlignedClip a = prepared(cx, &ax);
        const AlignedClip b = prepared(cy, &ay);
        const Alignment al = alignClips({ a, b });
        expectRowsPartitionTheKeyposes(al, { a, b });
        // The heel-strike truth of both clips (tests/data/truth).
        const auto strikes = [](const char* clip) {
            const std::string doc = test::readFile(
                test::testDataDir() / "truth" / (std::string(clip) + ".bvh.truth.json"));
            std::vector<int> out;
            const auto open = doc.find('[', doc.find("\"frames\""));
            for (size_t i = open + 1; doc[i] != ']';) {
                out.push_back(std::stoi(doc.substr(i)));
                i = doc.find_first_of(",]", i);
                if (doc[i] == ',')
                    ++i;
            }
            return out;
        };
        const auto near = [](const std::vector<int>& truth, int f) {
            for (int t : truth)
                if (std::abs(t - f) <= 6)
                    return true;
            return false;
        };
        const std::vector<int> sx = strikes(x), sy = strikes(y);
        int strikePairs = 0;
        for (const auto& row : al.rows) {
            if (row[0] < 0 || row[1] < 0)
                continue;
            if (!near(sx, row[0]) || !near(sy, row[1]))
                continue;
            ++strikePairs;
            EXPECT_EQ(leadingFoot(cx, ax.roles, row[0]), leadingFoot(cy, ay.roles, row[1]))
                << "frames " << row[0] << " / " << row[1] << ": a left strike met a right one";
        }
        EXPECT_GE(strikePairs, 2);
        EXPECT_GE(al.matched, int(std::min(a.frames.size(), b.frames.size())) - 1);
    }
}

TEST(Alignment, UnequalKeyposeCountsLeaveTheExtrasUnmatched)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", short_);
    KEYPOSE_REQUIRE_MOCAP("bvh/12_01.bvh", long_);
    const AlignedClip a = prepared(loadBvh(short_.string()));
    const AlignedClip b = prepared(loadBvh(long_.string()));
    ASSERT_NE(a.frames.size(), b.frames.size());
    const Alignment al = alignClips({ a, b });
    expectRowsPartitionTheKeyposes(al, { a, b });
    const int diff = std::abs(int(a.frames.size()) - int(b.frames.size()));
    int unmatched = 0;
    for (const auto& row : al.rows)
        unmatched += (row[0] < 0) + (row[1] < 0);
    EXPECT_GE(unmatched, diff);
    EXPECT_EQ(int(al.rows.size()), al.matched + unmatched);
    EXPECT_LE(al.matched, int(std::min(a.frames.size(), b.frames.size())));
    // The time map is strictly increasing through the matched keyposes.
    for (size_t k = 1; k < al.maps[1].knots.size(); ++k) {
        EXPECT_GT(al.maps[1].knots[k].first, al.maps[1].knots[k - 1].first);
        EXPECT_GT(al.maps[1].knots[k].second, al.maps[1].knots[k - 1].second);
    }
    // Rows in common-time order.
    for (size_t r = 1; r < al.rowTimes.size(); ++r)
        EXPECT_LE(al.rowTimes[r - 1], al.rowTimes[r]);
}

TEST(Alignment, AGenericSkeletonIsRefusedWithTheClipsName)
{
    Clip clip;
    clip.path = "creature.bvh";
    clip.skeleton.addJoint("root", -1, Eigen::Vector3d::Zero(),
        { Channel::Xposition, Channel::Yposition, Channel::Zposition });
    clip.motion.values = ChannelMatrix::Zero(3, 3);
    RoleMap roles;
    roles.generic = true;
    try {
        alignedClip(clip, roles, { 0 });
        FAIL();
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("creature.bvh: error: no human joint roles"),
            std::string::npos);
    }
}

}  // namespace
}  // namespace keypose
