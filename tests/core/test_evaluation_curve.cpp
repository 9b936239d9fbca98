// Lim & Thalmann curve simplification (a comparison method, paper §4.2) on a hand-worked
// piecewise-linear curve and on a real clip.
#include "core/evaluation/curve_simplification.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/pose_features.h"
#include "core/model/error.h"
#include "test_support.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace keypose {
namespace {

// A 2-D polyline through (0,0)@0, (3,0)@30, (3,4)@60, (0,4)@100, sampled at every frame.
Eigen::MatrixXd corners()
{
    const int at[] = { 0, 30, 60, 100 };
    const double xy[][2] = { { 0, 0 }, { 3, 0 }, { 3, 4 }, { 0, 4 } };
    Eigen::MatrixXd c(101, 2);
    for (int k = 0; k < 3; ++k)
        for (int f = at[k]; f <= at[k + 1]; ++f) {
            const double t = double(f - at[k]) / (at[k + 1] - at[k]);
            c(f, 0) = (1 - t) * xy[k][0] + t * xy[k + 1][0];
            c(f, 1) = (1 - t) * xy[k][1] + t * xy[k + 1][1];
        }
    return c;
}

TEST(CurveSimplification, HandWorkedPolyline)
{
    // Chord 0–100 runs (0,0) → (0,4): at frame f it is (0, 0.04 f). Distances are linear
    // between corners, so the largest is at a corner: frame 30 (3,0) vs (0,1.2) → √10.44 ≈ 3.23;
    // frame 60 (3,4) vs (0,2.4) → √11.56 = 3.4. First split at 60 (error 3.4).
    // Chord 0–60 runs (0,0) → (3,4): at 30 it is (1.5, 2), against (3,0) → 2.5.
    // Chord 60–100 is the curve itself: 0.
    const Eigen::MatrixXd c = corners();
    EXPECT_EQ(simplifyCurve(c, 1.0), (std::vector<int> { 0, 30, 60, 100 }));
    EXPECT_EQ(simplifyCurve(c, 2.49), (std::vector<int> { 0, 30, 60, 100 }));
    EXPECT_EQ(simplifyCurve(c, 2.51), (std::vector<int> { 0, 60, 100 }));
    EXPECT_EQ(simplifyCurve(c, 3.39), (std::vector<int> { 0, 60, 100 }));
    EXPECT_EQ(simplifyCurve(c, 3.41), (std::vector<int> { 0, 100 }));
}

TEST(CurveSimplification, EdgeCases)
{
    EXPECT_TRUE(simplifyCurve(Eigen::MatrixXd(0, 3), 1.0).empty());
    EXPECT_EQ(simplifyCurve(Eigen::MatrixXd::Zero(1, 3), 1.0), (std::vector<int> { 0 }));
    EXPECT_EQ(simplifyCurve(Eigen::MatrixXd::Zero(50, 3), 0.0), (std::vector<int> { 0, 49 }));
    EXPECT_THROW(simplifyCurve(Eigen::MatrixXd::Zero(5, 3), -1.0), AnalysisError);
}

// Distance of every frame to the polyline through the keys, computed here independently.
double worstError(const Eigen::MatrixXd& c, const std::vector<int>& keys)
{
    double worst = 0;
    for (size_t k = 0; k + 1 < keys.size(); ++k)
        for (int f = keys[k]; f <= keys[k + 1]; ++f) {
            const double t = double(f - keys[k]) / std::max(1, keys[k + 1] - keys[k]);
            worst = std::max(
                worst, (c.row(f) - (1 - t) * c.row(keys[k]) - t * c.row(keys[k + 1])).norm());
        }
    return worst;
}

TEST(CurveSimplification, RealWalkWithinTheMarginAndNested)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.string());
    const Analysis a = analyze(clip);
    std::vector<int> previous;
    for (double de : { 1.0, 0.5, 0.3, 0.2, 0.1 }) {
        const std::vector<int> keys = curveSimplificationKeyposes(clip, a, { de });
        ASSERT_GE(keys.size(), 2u);
        EXPECT_EQ(keys.front(), a.firstFrame);
        EXPECT_EQ(keys.back(), a.lastFrame);
        EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
        // Every pose within d_e of the simplified curve (the method's promise).
        const Eigen::MatrixXd c
            = principalJointSeries(clip, a.roles, a.firstFrame, a.lastFrame, a.bodyHeight);
        std::vector<int> rows = keys;
        for (int& r : rows)
            r -= a.firstFrame;
        EXPECT_LE(worstError(c, rows), de + 1e-12) << "d_e " << de;
        // A smaller margin only adds keys (the same splits, pruned later).
        EXPECT_TRUE(std::includes(keys.begin(), keys.end(), previous.begin(), previous.end()))
            << "d_e " << de;
        EXPECT_GE(keys.size(), previous.size());
        previous = keys;
    }
}

} // namespace
} // namespace keypose
