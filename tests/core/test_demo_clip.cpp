// The generated demo walk: structure, finite values, and a gait whose feet alternate on the floor.
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/model/demo_clip.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

namespace keypose {
namespace {

TEST(DemoClip, HasTheCmuMotionBuilderSkeleton)
{
    const Clip clip = makeDemoClip();
    EXPECT_EQ(clip.format, ClipFormat::Generated);
    EXPECT_EQ(clip.path, "demo-walk (generated)");
    const char* names[] = { "Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
        "RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "LowerBack", "Spine",
        "Spine1", "Neck", "Neck1", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
        "LeftFingerBase", "LeftHandIndex1", "LThumb", "RightShoulder", "RightArm", "RightForeArm",
        "RightHand", "RightFingerBase", "RightHandIndex1", "RThumb" };
    int joints = 0;
    for (int j = 0; j < clip.skeleton.jointCount(); ++j) {
        if (clip.skeleton.endSite[j])
            continue;
        ASSERT_LT(joints, 31);
        EXPECT_EQ(clip.skeleton.names[j], names[joints++]) << "joint " << j;
    }
    EXPECT_EQ(joints, 31);
    EXPECT_EQ(clip.skeleton.jointCount(), 38); // 31 joints + 7 end sites, as the MB release
    EXPECT_EQ(clip.skeleton.channelCount(), 96);
    for (int j = 1; j < clip.skeleton.jointCount(); ++j)
        EXPECT_LT(clip.skeleton.parents[j], j);
}

TEST(DemoClip, FramesAndValues)
{
    const Clip clip = makeDemoClip(6.0);
    EXPECT_DOUBLE_EQ(clip.motion.fps(), 120.0);
    EXPECT_EQ(clip.motion.frameCount(), 720);
    EXPECT_EQ(clip.motion.values.cols(), clip.skeleton.channelCount());
    EXPECT_TRUE(clip.motion.values.allFinite());
    EXPECT_EQ(makeDemoClip(2.5).motion.frameCount(), 300);
}

TEST(DemoClip, RestPoseIsHumanSized)
{
    const Clip clip = makeDemoClip();
    const Pose rest = restPose(clip.skeleton);
    double lo = 1e9, hi = -1e9;
    for (const auto& p : rest.positions) {
        lo = std::min(lo, p.y());
        hi = std::max(hi, p.y());
    }
    const double metres = (hi - lo) * clip.lengthUnitToMetres;
    EXPECT_GT(metres, 1.5);
    EXPECT_LT(metres, 1.9);
}

// Feet: on the floor (ankle at its standing height) in stance, lifted in swing; the two feet
// alternate, both are down in the short double-support phases, never both up (a walk).
TEST(DemoClip, FeetTouchTheGroundAlternately)
{
    const Clip clip = makeDemoClip(6.0);
    const int lFoot = clip.skeleton.find("LeftFoot");
    const int rFoot = clip.skeleton.find("RightFoot");
    const int lToe = clip.skeleton.find("LeftToeBase");
    const int rToe = clip.skeleton.find("RightToeBase");
    ASSERT_GE(lFoot, 0);
    ASSERT_GE(rFoot, 0);
    Pose pose;
    double groundMin = 1e9;
    int leftOnly = 0, rightOnly = 0, both = 0, none = 0, switches = 0;
    int last = -1; // 0 = left only, 1 = right only
    double travelStart = 0.0, travelEnd = 0.0;
    for (int f = 0; f < clip.motion.frameCount(); ++f) {
        computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
        groundMin = std::min({ groundMin, pose.positions[lToe].y(), pose.positions[rToe].y() });
        const bool l = pose.positions[lFoot].y() < 1.2;
        const bool r = pose.positions[rFoot].y() < 1.2;
        leftOnly += l && !r;
        rightOnly += r && !l;
        both += l && r;
        none += !l && !r;
        const int state = l && !r ? 0 : r && !l ? 1 : -1;
        if (state >= 0 && last >= 0 && state != last)
            ++switches;
        if (state >= 0)
            last = state;
        if (f == 0)
            travelStart = pose.positions[0].z();
        travelEnd = pose.positions[0].z();
    }
    EXPECT_NEAR(groundMin, 0.1, 0.05); // toes rest just above y = 0
    EXPECT_EQ(none, 0);
    EXPECT_GT(leftOnly, 100);
    EXPECT_GT(rightOnly, 100);
    EXPECT_GT(both, 50);
    EXPECT_GE(switches, 9); // 6 s at 1.1 s per cycle: ~11 single-support changes
    EXPECT_GT((travelEnd - travelStart) * clip.lengthUnitToMetres, 5.0); // ~1 m/s forward
}

// The engine finds the heel strikes: one keypose per step (every 66 frames = 0.55 s), each
// within a few frames of a strike, and no keypose elsewhere.
TEST(DemoClip, EngineFindsTheHeelStrikes)
{
    const Clip clip = makeDemoClip(6.0);
    const Analysis analysis = analyze(clip);
    ASSERT_GE(analysis.keyposes.size(), 9u);
    EXPECT_LE(analysis.keyposes.size(), 11u);
    constexpr int kStep = 66; // 1.1 s cycle at 120 fps, two steps
    for (int k : analysis.keyposes) {
        const int nearest = ((k + kStep / 2) / kStep) * kStep;
        EXPECT_LE(std::abs(k - nearest), 8) << "keypose " << k;
    }
    for (std::size_t i = 1; i < analysis.keyposes.size(); ++i)
        EXPECT_NEAR(analysis.keyposes[i] - analysis.keyposes[i - 1], kStep, 3);
}

} // namespace
} // namespace keypose
