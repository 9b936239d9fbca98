// Clips out as BVH (core/io/clip_export): hand-worked exported frames on a tiny skeleton (slerp
// halfway through a 90° turn is 45° in the written channel, the root's translation linear, held
// ends, --hold steps, Euler angles continuous across ±180°, a two-axis joint rewritten to three),
// ranges, refusals; and the real clips (BVH, ASF/AMC with its axis frames, glTF) read back by our
// reader: every frame of a plain export, every keypose of a keyframe export equal to the
// original's joint positions within 1e-4 body heights, the frames between equal to rebuiltPose.
#include "core/io/clip_export.h"

#include "core/evaluation/reconstruction.h"
#include "core/formats/bvh.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <cmath>
#include <gtest/gtest.h>

namespace keypose {
namespace {

// A root (positions, then rotations `order`) with one child bone of length 1 along +X (End
// Site); frames as x, y, z, r1, r2, r3 (degrees).
Clip tinyClip(std::vector<Channel> order, const std::vector<std::vector<float>>& frames)
{
    Clip clip;
    clip.path = "tiny.bvh";
    std::vector<Channel> channels = { Channel::Xposition, Channel::Yposition, Channel::Zposition };
    channels.insert(channels.end(), order.begin(), order.end());
    clip.skeleton.addJoint("Root", -1, Eigen::Vector3d::Zero(), channels);
    clip.skeleton.addJoint("Root_End", 0, Eigen::Vector3d(1, 0, 0), {}, true);
    clip.motion.frameTime = 0.1;
    clip.motion.values.setZero(Eigen::Index(frames.size()), Eigen::Index(channels.size()));
    for (std::size_t f = 0; f < frames.size(); ++f)
        for (std::size_t c = 0; c < frames[f].size(); ++c)
            clip.motion.values(Eigen::Index(f), Eigen::Index(c)) = frames[f][c];
    return clip;
}

const std::vector<Channel> kZxy = { Channel::Zrotation, Channel::Xrotation, Channel::Yrotation };

Clip readBack(const std::string& text) { return parseBvh(text, "exported.bvh"); }

// Largest distance between two poses' joints, over joints of the same name.
double maxDistance(const Clip& a, int fa, const Clip& b, int fb)
{
    const Pose pa = poseAt(a, fa), pb = poseAt(b, fb);
    double worst = 0.0;
    for (int j = 0; j < a.skeleton.jointCount(); ++j) {
        const int k = b.skeleton.find(a.skeleton.names[j]);
        EXPECT_GE(k, 0) << a.skeleton.names[j];
        if (k >= 0)
            worst = std::max(worst, (pa.positions[j] - pb.positions[k]).norm());
    }
    return worst;
}

TEST(ClipExport, HalfwayThroughANinetyDegreeTurnIsWrittenAsFortyFive)
{
    // Keyposes 0 (at x = 0, no turn) and 4 (x = 4, 90° about Z). Frame 2: 45° about Z, x = 2,
    // by hand; frame 1: 22.5°, x = 1. The file's own frames 1–3 (garbage) are not used.
    const Clip clip = tinyClip(kZxy,
        { { 0, 0, 0, 0, 0, 0 }, { 9, 9, 9, 9, 9, 9 }, { 9, 9, 9, 9, 9, 9 },
            { 9, 9, 9, 9, 9, 9 }, { 4, 0, 0, 90, 0, 0 } });
    ExportOptions o;
    o.motion = ExportMotion::Keyframes;
    o.keyposes = { 0, 4 };
    const Clip out = exportedClip(clip, o);
    ASSERT_EQ(out.skeleton.channels[0], clip.skeleton.channels[0]); // the source's order kept
    EXPECT_NEAR(out.motion.values(2, 0), 2.0, 1e-6);
    EXPECT_NEAR(out.motion.values(2, 3), 45.0, 1e-4); // Zrotation
    EXPECT_NEAR(out.motion.values(2, 4), 0.0, 1e-4);
    EXPECT_NEAR(out.motion.values(2, 5), 0.0, 1e-4);
    EXPECT_NEAR(out.motion.values(1, 0), 1.0, 1e-6);
    EXPECT_NEAR(out.motion.values(1, 3), 22.5, 1e-4);
    // The keyposes themselves: the file's values exactly.
    EXPECT_EQ(out.motion.values.row(4), clip.motion.values.row(4));
    // Through the text and our reader: the child on the unit circle at 45°.
    const Clip back = readBack(exportBvhText(clip, o));
    const Pose p = poseAt(back, 2);
    EXPECT_NEAR(p.positions[1].x(), 2.0 + std::cos(M_PI / 4), 1e-6);
    EXPECT_NEAR(p.positions[1].y(), std::sin(M_PI / 4), 1e-6);
}

TEST(ClipExport, EndsAreHeldAndHoldSteps)
{
    const Clip clip = tinyClip(kZxy,
        { { 1, 0, 0, 5, 0, 0 }, { 2, 0, 0, 10, 0, 0 }, { 3, 0, 0, 20, 0, 0 }, { 4, 0, 0, 30, 0, 0 },
            { 5, 0, 0, 40, 0, 0 }, { 6, 0, 0, 50, 0, 0 } });
    ExportOptions o;
    o.keyposes = { 1, 3 };
    o.motion = ExportMotion::Keyframes;
    const Clip slerped = exportedClip(clip, o);
    EXPECT_EQ(slerped.motion.values.row(0), clip.motion.values.row(1)); // before the first: held
    EXPECT_EQ(slerped.motion.values.row(5), clip.motion.values.row(3)); // after the last: held
    EXPECT_EQ(slerped.motion.values.row(4), clip.motion.values.row(3));
    EXPECT_NEAR(slerped.motion.values(2, 3), 20.0, 1e-4); // halfway 10° → 30°
    o.motion = ExportMotion::Hold;
    const Clip held = exportedClip(clip, o);
    const int want[] = { 1, 1, 1, 3, 3, 3 };
    for (int f = 0; f < 6; ++f)
        EXPECT_EQ(held.motion.values.row(f), clip.motion.values.row(want[f])) << f;
    // A range: frames 2 … 4 of the rebuilt clip (keyposes outside the range still count).
    o.motion = ExportMotion::Keyframes;
    o.first = 2;
    o.last = 4;
    const Clip part = exportedClip(clip, o);
    ASSERT_EQ(part.motion.frameCount(), 3);
    for (int f = 0; f < 3; ++f)
        EXPECT_EQ(part.motion.values.row(f), slerped.motion.values.row(f + 2)) << f;
}

TEST(ClipExport, EulerAnglesStayContinuousAcrossOneEighty)
{
    // 170° to −170° about Z is a 20° turn through 180°: frame 1 is written as 180 (not −180),
    // near its neighbours, and frame 2 keeps the file's −170 (a keypose: its values exactly).
    const Clip clip = tinyClip(kZxy, { { 0, 0, 0, 170, 0, 0 }, {}, { 0, 0, 0, -170, 0, 0 } });
    ExportOptions o;
    o.motion = ExportMotion::Keyframes;
    o.keyposes = { 0, 2 };
    const Clip out = exportedClip(clip, o);
    EXPECT_NEAR(out.motion.values(1, 3), 180.0, 1e-3);
    EXPECT_NEAR(out.motion.values(1, 4), 0.0, 1e-3);
    EXPECT_NEAR(out.motion.values(1, 5), 0.0, 1e-3);
    EXPECT_EQ(out.motion.values(2, 3), -170.0f);
}

TEST(ClipExport, ATwoAxisJointIsRewrittenToThreeWhenSlerped)
{
    // Rotations X then Y only: a slerp between two such rotations needs a third axis; the joint
    // is written Z Y X after its positions, and our reader's pose is rebuiltPose's.
    const Clip clip = tinyClip({ Channel::Xrotation, Channel::Yrotation },
        { { 0, 0, 0, 0, 0 }, {}, {}, { 0, 0, 0, 80, 70 } });
    ExportOptions o;
    o.motion = ExportMotion::Keyframes;
    o.keyposes = { 0, 3 };
    const Clip out = exportedClip(clip, o);
    const std::vector<Channel> want = { Channel::Xposition, Channel::Yposition,
        Channel::Zposition, Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };
    EXPECT_EQ(out.skeleton.channels[0], want);
    const Clip back = readBack(exportBvhText(clip, o));
    for (int f = 0; f < 4; ++f) {
        const Pose rebuilt = rebuiltPose(clip, { 0, 3 }, f);
        EXPECT_NEAR((poseAt(back, f).positions[1] - rebuilt.positions[1]).norm(), 0.0, 1e-6) << f;
    }
    // The plain export keeps the two channels.
    EXPECT_EQ(exportedClip(clip, {}).skeleton.channels[0], clip.skeleton.channels[0]);
}

TEST(ClipExport, RangesAndRefusals)
{
    EXPECT_EQ(parseFrameRange("3:7", 10).first, 3);
    EXPECT_EQ(parseFrameRange("3:7", 10).last, 7);
    EXPECT_EQ(parseFrameRange(":5", 10).first, 0);
    EXPECT_EQ(parseFrameRange("2:", 10).last, 9);
    EXPECT_EQ(parseFrameRange("4:4", 10).last, 4);
    for (const char* bad : { "7:3", "0:10", "-1:3", "x:3", "3", "3:4:5", "1.5:3", "" }) {
        try {
            parseFrameRange(bad, 10);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("range '"), std::string::npos) << e.what();
        }
    }
    const Clip clip = tinyClip(kZxy, { {}, {}, {} });
    ExportOptions o;
    o.first = 2;
    o.last = 1;
    EXPECT_THROW(exportedClip(clip, o), std::invalid_argument);
    o = {};
    o.last = 3;
    EXPECT_THROW(exportedClip(clip, o), std::invalid_argument);
    o = {};
    o.motion = ExportMotion::Keyframes; // no keyposes
    EXPECT_THROW(exportedClip(clip, o), std::invalid_argument);
    o.keyposes = { 7 }; // none inside the clip
    EXPECT_THROW(exportedClip(clip, o), std::invalid_argument);

    test::TempDir dir;
    Clip onDisk = clip;
    onDisk.path = (dir.path / "in.bvh").string();
    test::writeFile(onDisk.path, "original");
    EXPECT_THROW(exportBvh(onDisk, onDisk.path, {}), std::invalid_argument);
    EXPECT_THROW(exportBvh(onDisk, (dir.path / "." / "in.bvh").string(), {}),
        std::invalid_argument);
    EXPECT_EQ(test::readFile(onDisk.path), "original");
    EXPECT_THROW(exportBvh(onDisk, (dir.path / "no" / "out.bvh").string(), {}),
        std::runtime_error);
    // Cancelled: nothing written.
    o = {};
    o.progress = [](int, int) { return false; };
    EXPECT_THROW(exportBvh(onDisk, (dir.path / "out.bvh").string(), o), ExportCancelled);
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out.bvh"));
    int calls = 0;
    o.progress = [&](int done, int total) {
        EXPECT_LE(done, total);
        ++calls;
        return true;
    };
    exportBvh(onDisk, (dir.path / "out.bvh").string(), o);
    EXPECT_GE(calls, 1);
    EXPECT_EQ(readBack(test::readFile(dir.path / "out.bvh")).motion.frameCount(), 3);
}

// A real clip exported plainly (every frame) and as keyframes: read back by our reader, the
// joints equal the original's at every frame / keypose within 1e-4 body heights; between
// keyposes equal to rebuiltPose (the Euler angles written are the slerped rotation).
void checkRealClip(const std::string& path, bool axisFrames)
{
    const Clip clip = loadClip(path);
    const Analysis analysis = analyze(clip, {});
    const double tol = 1e-4 * analysis.bodyHeight;
    ASSERT_GE(analysis.keyposes.size(), 2u);

    const Clip plain = readBack(exportBvhText(clip, {}));
    ASSERT_EQ(plain.motion.frameCount(), clip.motion.frameCount());
    ASSERT_EQ(plain.skeleton.names, clip.skeleton.names); // joints, names, order, End Sites
    EXPECT_NEAR(plain.motion.frameTime, clip.motion.frameTime, 1e-7);
    // A source with axis frames (ASF) has its rotations re-expressed; the others' are copied.
    bool anyAxis = false;
    for (const Eigen::Matrix3d& c : clip.skeleton.axes)
        anyAxis = anyAxis || !c.isIdentity(0.0);
    EXPECT_EQ(anyAxis, axisFrames);
    // A joint keeps its channels, or (an ASF bone with fewer than three axes in an axis frame)
    // gets Z Y X; ASF and glTF sources are read as Z Y X already.
    const std::vector<Channel> zyx = { Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };
    int kept = 0;
    for (int j = 0; j < clip.skeleton.jointCount(); ++j) {
        const bool same = plain.skeleton.channels[j] == clip.skeleton.channels[j];
        kept += same;
        if (!same) {
            EXPECT_TRUE(axisFrames) << clip.skeleton.names[j];
            EXPECT_EQ(plain.skeleton.channels[j], zyx) << clip.skeleton.names[j];
        }
    }
    EXPECT_GT(kept, 0);
    if (!axisFrames) // copied
        EXPECT_LT((plain.motion.values - clip.motion.values).cwiseAbs().maxCoeff(), 1e-5f);
    double worst = 0.0;
    for (int f = 0; f < clip.motion.frameCount(); ++f)
        worst = std::max(worst, maxDistance(clip, f, plain, f));
    EXPECT_LT(worst, tol) << "every frame of the plain export";

    ExportOptions o;
    o.motion = ExportMotion::Keyframes;
    o.keyposes = analysis.keyposes;
    const Clip keyed = readBack(exportBvhText(clip, o));
    ASSERT_EQ(keyed.motion.frameCount(), clip.motion.frameCount());
    worst = 0.0;
    for (int k : analysis.keyposes)
        worst = std::max(worst, maxDistance(clip, k, keyed, k));
    EXPECT_LT(worst, tol) << "at the keyposes";
    worst = 0.0;
    for (std::size_t i = 0; i + 1 < analysis.keyposes.size(); ++i) {
        const int f = (analysis.keyposes[i] + analysis.keyposes[i + 1]) / 2;
        const Pose want = rebuiltPose(clip, analysis.keyposes, f);
        const Pose got = poseAt(keyed, f);
        for (int j = 0; j < clip.skeleton.jointCount(); ++j)
            worst = std::max(worst, (want.positions[j] - got.positions[j]).norm());
    }
    EXPECT_LT(worst, tol) << "between keyposes";
    // Trimmed: frame i is the original's frame FIRST + i.
    ExportOptions r;
    r.first = 11;
    r.last = clip.motion.frameCount() - 7;
    const Clip trimmed = readBack(exportBvhText(clip, r));
    ASSERT_EQ(trimmed.motion.frameCount(), r.last - r.first + 1);
    worst = 0.0;
    for (int f = 0; f < trimmed.motion.frameCount(); f += 5)
        worst = std::max(worst, maxDistance(clip, r.first + f, trimmed, f));
    EXPECT_LT(worst, tol) << "trimmed";
}

TEST(ClipExport, RealBvhClip)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    checkRealClip(path.string(), false);
    // The channels of a BVH source are copied: the values read back are the file's.
    const Clip clip = loadClip(path.string());
    const Clip back = readBack(exportBvhText(clip, {}));
    EXPECT_LT((back.motion.values - clip.motion.values).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ClipExport, RealSixChannelBvhClip)
{
    KEYPOSE_REQUIRE_MOCAP("bvh-other/bandainamco_dataset-1_walk_normal_001.bvh", path);
    checkRealClip(path.string(), false);
}

TEST(ClipExport, RealAsfAmcClipLosesItsAxisFrames)
{
    // ASF bones rotate in their axis frame (C · M · Cᵀ): written as plain Z Y X channels.
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_05.amc", path);
    checkRealClip(path.string(), true);
}

TEST(ClipExport, RealGltfClip)
{
    KEYPOSE_REQUIRE_MOCAP("../formats/gltf/CesiumMan.glb", path);
    checkRealClip(path.string(), false);
}

} // namespace
} // namespace keypose
