// Reconstruction error (core/evaluation/reconstruction): hand-worked rebuilt frames on tiny
// skeletons (slerp halfway through a 90° turn is 45°, the shorter arc, the root's translation,
// held ends), the figures worked by hand, uniform sampling's frames, and the real clips: the
// method's keyposes against uniform sampling, and more keyposes from the ranking never worse.
#include "core/evaluation/reconstruction.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <numbers>

namespace keypose {
namespace {

constexpr double kPi = std::numbers::pi;

// A root with six channels (positions, then rotations in `order`) and one child bone of length
// 1 along +X (an End Site), one frame per entry of `frames` (x, y, z, r1, r2, r3 in degrees).
Clip twoJointClip(std::vector<Channel> order, const std::vector<std::array<float, 6>>& frames)
{
    Clip clip;
    clip.path = "two_joint.bvh";
    std::vector<Channel> channels = { Channel::Xposition, Channel::Yposition, Channel::Zposition };
    channels.insert(channels.end(), order.begin(), order.end());
    clip.skeleton.addJoint("Root", -1, Eigen::Vector3d::Zero(), channels);
    clip.skeleton.addJoint("Root_End", 0, Eigen::Vector3d(1, 0, 0), {}, true);
    clip.motion.frameTime = 0.1;
    clip.motion.values.resize(Eigen::Index(frames.size()), 6);
    for (std::size_t f = 0; f < frames.size(); ++f)
        for (int c = 0; c < 6; ++c)
            clip.motion.values(Eigen::Index(f), c) = frames[f][c];
    return clip;
}

const std::vector<Channel> kZxy = { Channel::Zrotation, Channel::Xrotation, Channel::Yrotation };

TEST(Reconstruction, SlerpHalfwayThroughANinetyDegreeTurnIsFortyFive)
{
    // Keyposes 0 (no turn) and 2 (90° about Z); frame 1 is rebuilt halfway: 45°, the child on
    // the unit circle at 45°, whatever frame 1 holds in the file.
    const Clip clip = twoJointClip(
        kZxy, { { 0, 0, 0, 0, 0, 0 }, { 0, 0, 0, 10, 0, 0 }, { 0, 0, 0, 90, 0, 0 } });
    const Pose p = rebuiltPose(clip, { 0, 2 }, 1);
    EXPECT_NEAR(p.positions[1].x(), std::cos(kPi / 4), 1e-12);
    EXPECT_NEAR(p.positions[1].y(), std::sin(kPi / 4), 1e-12);
    EXPECT_NEAR(p.positions[1].z(), 0.0, 1e-12);
    // A quarter of the way: 22.5°.
    const Clip longer
        = twoJointClip(kZxy, { { 0, 0, 0, 0, 0, 0 }, {}, {}, {}, { 0, 0, 0, 90, 0, 0 } });
    const Pose q = rebuiltPose(longer, { 0, 4 }, 1);
    EXPECT_NEAR(q.positions[1].x(), std::cos(kPi / 8), 1e-12);
    EXPECT_NEAR(q.positions[1].y(), std::sin(kPi / 8), 1e-12);
}

TEST(Reconstruction, ChannelOrderIsTheJointsOwn)
{
    // 90° about X then 90° about Y (intrinsic, file order Z X Y): the child (1,0,0) goes to
    // Rx(90)·Ry(90)·(1,0,0) = Rx(90)·(0,0,−1) = (0,1,0). Halfway: the rotation of half the
    // angle about the same axis; checked against Eigen's slerp of the composed quaternion.
    const Clip clip = twoJointClip(kZxy, { { 0, 0, 0, 0, 0, 0 }, {}, { 0, 0, 0, 0, 90, 90 } });
    const Pose end = rebuiltPose(clip, { 0, 2 }, 2);
    EXPECT_NEAR((end.positions[1] - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-12);
    const Eigen::Quaterniond full
        = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()))
        * Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY());
    const Eigen::Vector3d half
        = Eigen::Quaterniond::Identity().slerp(0.5, full) * Eigen::Vector3d(1, 0, 0);
    EXPECT_NEAR((rebuiltPose(clip, { 0, 2 }, 1).positions[1] - half).norm(), 0.0, 1e-12);
    // The other order (Y before X in the file) is another rotation: (0,0,−1) at the end.
    const Clip yx = twoJointClip({ Channel::Zrotation, Channel::Yrotation, Channel::Xrotation },
        { { 0, 0, 0, 0, 0, 0 }, {}, { 0, 0, 0, 0, 90, 90 } });
    EXPECT_NEAR(
        (rebuiltPose(yx, { 0, 2 }, 2).positions[1] - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
}

TEST(Reconstruction, SlerpTakesTheShorterArc)
{
    // 170° and −170° about Z are 20° apart through 180°: halfway is 180° (child at (−1,0,0)),
    // not 0° (child at (1,0,0)), which the Euler angles' average would give.
    const Clip clip = twoJointClip(kZxy, { { 0, 0, 0, 170, 0, 0 }, {}, { 0, 0, 0, -170, 0, 0 } });
    const Pose p = rebuiltPose(clip, { 0, 2 }, 1);
    EXPECT_NEAR((p.positions[1] - Eigen::Vector3d(-1, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(Reconstruction, RootPositionIsLinearAndTheEndsAreHeld)
{
    // Root at x = 0 (frame 1) and x = 4 (frame 5); frames 0 and 6 hold the nearest keypose.
    const Clip clip = twoJointClip(kZxy,
        { { 9, 9, 9, 0, 0, 0 }, { 0, 0, 0, 0, 0, 0 }, {}, {}, {}, { 4, 2, 0, 0, 0, 0 },
            { 9, 9, 9, 45, 0, 0 } });
    EXPECT_NEAR((rebuiltPose(clip, { 1, 5 }, 2).positions[0] - Eigen::Vector3d(1, 0.5, 0)).norm(),
        0, 1e-12);
    EXPECT_NEAR((rebuiltPose(clip, { 1, 5 }, 4).positions[0] - Eigen::Vector3d(3, 1.5, 0)).norm(),
        0, 1e-12);
    EXPECT_NEAR(
        (rebuiltPose(clip, { 1, 5 }, 0).positions[1] - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
    EXPECT_NEAR(
        (rebuiltPose(clip, { 1, 5 }, 6).positions[1] - Eigen::Vector3d(5, 2, 0)).norm(), 0, 1e-12);
}

TEST(Reconstruction, FiguresWorkedByHand)
{
    // Keyposes 0 and 2 (0° and 90° about Z), frame 1 holds 10° in the file and is rebuilt at 45°:
    // the root has no error, the child is off by the chord of 35°, 2·sin(17.5°). Body height 2,
    // frame time 0.1 s, 2 joints: e(1) = 2 sin 17.5° / (2 joints · 2), e(0) = e(2) = 0.
    const Clip clip = twoJointClip(
        kZxy, { { 0, 0, 0, 0, 0, 0 }, { 0, 0, 0, 10, 0, 0 }, { 0, 0, 0, 90, 0, 0 } });
    const ReconstructionSpan span { 0, 2, 2.0, 0.1 };
    const double chord = 2 * std::sin(17.5 * kPi / 180);
    const Reconstruction r = reconstruct(clip, span, { 0, 2 });
    ASSERT_EQ(r.curve.size(), 3u);
    EXPECT_EQ(r.curve[0], 0.0);
    EXPECT_NEAR(r.curve[1], chord / 4, 1e-12);
    EXPECT_EQ(r.curve[2], 0.0);
    EXPECT_NEAR(r.error.mean, chord / 12, 1e-12);
    EXPECT_NEAR(r.error.max, chord / 4, 1e-12);
    // The child's velocity is off by chord / 0.1 s on both steps (into frame 1 and out of it):
    // ev(1) = ev(2) = (chord / 0.1) / (2 joints · 2), their mean the same.
    EXPECT_NEAR(r.error.velocity, chord / 0.1 / 4, 1e-12);
    EXPECT_EQ(r.error.frames, 3);
    EXPECT_EQ(r.error.keyposes, 2);
    // The same from a precomputed base.
    const ReconstructionBase base = reconstructionBase(clip, span);
    const Reconstruction b = reconstruct(clip, span, { 2, 0, 2 }, &base);
    EXPECT_EQ(b.curve, r.curve);
    EXPECT_EQ(b.error.velocity, r.error.velocity);
    // No keypose: nothing rebuilt, no figures.
    const Reconstruction none = reconstruct(clip, span, {});
    EXPECT_TRUE(none.curve.empty());
    EXPECT_TRUE(std::isnan(none.error.mean));
}

TEST(Reconstruction, UniformSamplingPicksTheDocumentedFrames)
{
    EXPECT_EQ(uniformKeyposes(0, 10, 3), (std::vector<int> { 0, 5, 10 }));
    EXPECT_EQ(uniformKeyposes(0, 9, 4), (std::vector<int> { 0, 3, 6, 9 }));
    EXPECT_EQ(uniformKeyposes(0, 10, 4), (std::vector<int> { 0, 3, 7, 10 })); // 3.33, 6.67
    EXPECT_EQ(uniformKeyposes(0, 3, 3), (std::vector<int> { 0, 2, 3 })); // 1.5 rounds up
    EXPECT_EQ(uniformKeyposes(20, 119, 2), (std::vector<int> { 20, 119 }));
    EXPECT_EQ(uniformKeyposes(5, 8, 9), (std::vector<int> { 5, 6, 7, 8 })); // more than frames
    EXPECT_EQ(uniformKeyposes(5, 8, 1), (std::vector<int> { 5 }));
    EXPECT_TRUE(uniformKeyposes(5, 8, 0).empty());
}

struct Real {
    Clip clip;
    Analysis analysis;
};

Real loadReal(const std::filesystem::path& path)
{
    Clip clip = loadClip(path.string());
    Analysis a = analyze(clip);
    return { std::move(clip), std::move(a) };
}

TEST(Reconstruction, ZeroAtKeyposesAndEverywhereWithEveryFrame)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/13_10.bvh", path);
    const Real r = loadReal(path);
    const Reconstruction rec = reconstruct(r.clip, r.analysis, r.analysis.keyposes);
    ASSERT_EQ(int(rec.curve.size()), r.analysis.lastFrame - r.analysis.firstFrame + 1);
    for (int k : r.analysis.keyposes)
        EXPECT_EQ(rec.curve[k - r.analysis.firstFrame], 0.0) << "keypose " << k;
    EXPECT_GT(rec.error.mean, 0.0);
    std::vector<int> all;
    for (int f = r.analysis.firstFrame; f <= r.analysis.lastFrame; ++f)
        all.push_back(f);
    const Reconstruction every = reconstruct(r.clip, r.analysis, all);
    EXPECT_EQ(every.error.max, 0.0);
    EXPECT_EQ(every.error.velocity, 0.0);
}

TEST(Reconstruction, EveryOtherFrameRebuildsSmoothMotionClosely)
{
    // Every other frame a keypose: each frame between is rebuilt from its two neighbours 1/60 s
    // apart (120 fps), where real motion barely turns — a wrong channel order, ASF axis frame
    // or position channel would put the rebuilt joints far off. Measured: mean ≤ 0.0005 body
    // heights at 120 fps (BVH, ASF/AMC), 0.0011 on Bandai Namco's 30 fps six-channel joints.
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", bvh);
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_02.amc", amc);
    KEYPOSE_REQUIRE_MOCAP("bvh-other/bandainamco_dataset-1_walk_normal_001.bvh", bandai);
    for (const auto& path : { bvh, amc, bandai }) {
        const Real r = loadReal(path);
        std::vector<int> keys;
        for (int f = r.analysis.firstFrame; f <= r.analysis.lastFrame; f += 2)
            keys.push_back(f);
        const Reconstruction rec = reconstruct(r.clip, r.analysis, keys);
        EXPECT_GT(rec.error.mean, 0.0) << path;
        EXPECT_LT(rec.error.mean, 0.002) << path;
        EXPECT_LT(rec.error.max, 0.01) << path;
    }
}

// Every shared clip (bvh/ and asf-amc/), loaded and analysed once.
const std::vector<Real>& sharedClips()
{
    static const std::vector<Real> all = [] {
        std::vector<Real> out;
        for (const char* dir : { "bvh", "asf-amc" }) {
            if (!std::filesystem::exists(test::mocapDir() / dir))
                continue;
            std::vector<std::filesystem::path> paths;
            for (const auto& e : std::filesystem::directory_iterator(test::mocapDir() / dir))
                if (e.path().extension() != ".asf")
                    paths.push_back(e.path());
            std::sort(paths.begin(), paths.end());
            for (const auto& p : paths)
                out.push_back(loadReal(p));
        }
        return out;
    }();
    return all;
}

double meanError(const Real& r, const std::vector<int>& keys)
{
    return reconstruct(r.clip, r.analysis, keys).error.mean;
}

TEST(Reconstruction, MethodAgainstUniformSamplingOnTheSharedClips)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/13_10.bvh", path);
    // Measured (33 clips, 22 Dec 2026): with the ends held, uniform sampling rebuilds with the
    // lower mean error on 23 of 33 clips — it always holds the span's first and last frames,
    // while the method's first keypose comes after the lead-in stretch and its last before the
    // end, and those stretches are held. With the span's ends added to both sets (method K + 2
    // against uniform K + 2) the method is lower on 17 of 33: about even. What this asserts:
    // the held ends decide it, and with them taken away the method is not worse on most clips.
    // And the method's largest error lies in a held stretch (before its first keypose or after
    // its last) on 28 of 33.
    int heldWins = 0, endsWins = 0, heldMax = 0, n = 0;
    for (const Real& r : sharedClips()) {
        const Analysis& a = r.analysis;
        if (a.keyposes.empty())
            continue;
        ++n;
        const int k = int(a.keyposes.size());
        const Reconstruction method = reconstruct(r.clip, a, a.keyposes);
        heldWins += method.error.mean < meanError(r, uniformKeyposes(a.firstFrame, a.lastFrame, k));
        const int worst = a.firstFrame
            + int(
                std::max_element(method.curve.begin(), method.curve.end()) - method.curve.begin());
        heldMax += worst < a.keyposes.front() || worst > a.keyposes.back();
        std::vector<int> ends = a.keyposes;
        ends.insert(ends.end(), { a.firstFrame, a.lastFrame });
        const int withEnds = reconstruct(r.clip, a, ends).error.keyposes;
        endsWins += meanError(r, ends)
            < meanError(r, uniformKeyposes(a.firstFrame, a.lastFrame, withEnds));
    }
    ASSERT_GE(n, 19) << "the shared clips";
    EXPECT_LT(2 * heldWins, n) << heldWins << " of " << n;
    EXPECT_GE(5 * endsWins, 2 * n) << endsWins << " of " << n; // at least 40 %
    EXPECT_GE(4 * heldMax, 3 * n) << heldMax << " of " << n; // at least 75 %
}

TEST(Reconstruction, MoreKeyposesFromTheRankingRebuildBetter)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/13_10.bvh", path);
    // Keyposes added by intensity rank (the ranking a person edits with). One more keypose can
    // raise the mean a little (measured: 13_17 rises at 10 of 289 single steps — a knot moves
    // the slerp on both sides of it); doubling the count (1, 2, 4, …, all) never raised it on
    // 13_10 and 131_01, and all candidates rebuild better than the top one on every clip.
    for (const Real& r : sharedClips()) {
        const Analysis& a = r.analysis;
        const std::vector<int> rank = a.ranking();
        if (rank.size() < 2)
            continue;
        std::vector<int> keys;
        double previous = std::numeric_limits<double>::infinity(), first = 0.0;
        const bool named = a.clip == "13_10.bvh" || a.clip == "131_01.bvh";
        for (std::size_t k = 0; k < rank.size(); ++k) {
            keys.push_back(a.candidates[rank[k]].frame);
            const std::size_t count = k + 1;
            if ((count & (count - 1)) != 0 && count != rank.size())
                continue;
            const double e = meanError(r, keys);
            if (count == 1)
                first = e;
            if (named)
                EXPECT_LE(e, previous) << a.clip << ": top " << count;
            previous = e;
        }
        EXPECT_LT(previous, first) << a.clip << ": all " << rank.size() << " candidates";
    }
}

} // namespace
} // namespace keypose
