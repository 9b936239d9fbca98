// The F-measure (paper §4.4) on hand-worked cases, and against a brute-force matcher.
#include "core/evaluation/fmeasure.h"
#include "core/model/error.h"

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <gtest/gtest.h>
#include <random>

namespace keypose {
namespace {

TEST(FMeasure, ToleranceIsAQuarterOfTheMeanInterval)
{
    // Sorted 10 30 70 110: intervals 20, 40, 40 -> mean 100/3 -> tolerance 25/3.
    EXPECT_DOUBLE_EQ(truthTolerance({ 70, 10, 30, 50 + 60 }), 0.25 * (20 + 40 + 40) / 3.0);
    EXPECT_THROW(truthTolerance({ 5 }), AnalysisError);
    EXPECT_THROW(truthTolerance({}), AnalysisError);
}

TEST(FMeasure, HandWorkedClip)
{
    // Truth 10 30 50 70: mean interval 20, tolerance 5, span (5, 75).
    // Detections 3 and 80 lie outside the span: 4 in span (12 29 36 55).
    // 12-10 = 2 < 5 correct; 29-30 = 1 correct; 36: 6 from 30, 14 from 50: wrong;
    // 55-50 = 5 is not < 5: wrong. Correct 2: P = 2/4, R = 2/4, F = 0.5.
    const Score s = scoreKeyposes({ 3, 12, 29, 36, 55, 80 }, { 10, 30, 50, 70 });
    EXPECT_DOUBLE_EQ(s.tolerance, 5.0);
    EXPECT_DOUBLE_EQ(s.span.first, 5.0);
    EXPECT_DOUBLE_EQ(s.span.last, 75.0);
    EXPECT_EQ(s.detected, 6);
    EXPECT_EQ(s.detectedInSpan, 4);
    EXPECT_EQ(s.truth, 4);
    EXPECT_EQ(s.correct, 2);
    EXPECT_DOUBLE_EQ(s.precision, 0.5);
    EXPECT_DOUBLE_EQ(s.recall, 0.5);
    EXPECT_DOUBLE_EQ(s.f, 0.5);
    const std::vector<std::pair<int, int>> pairs { { 12, 10 }, { 29, 30 } };
    EXPECT_EQ(s.pairs, pairs);
}

TEST(FMeasure, OneToOneTwoDetectionsNearOneTruth)
{
    // Truth 10 30: tolerance 5. Detections 8 and 12 are both 2 from truth 10; only one may
    // count (one-to-one), a tie that goes to the earlier detection. P = 1/2, R = 1/2, F = 0.5.
    const Score s = scoreKeyposes({ 12, 8 }, { 10, 30 });
    EXPECT_EQ(s.correct, 1);
    EXPECT_DOUBLE_EQ(s.precision, 0.5);
    EXPECT_DOUBLE_EQ(s.recall, 0.5);
    EXPECT_DOUBLE_EQ(s.f, 0.5);
    ASSERT_EQ(s.pairs.size(), 1u);
    EXPECT_EQ(s.pairs[0], std::make_pair(8, 10));
}

TEST(FMeasure, TieOneDetectionBetweenTwoTruths)
{
    // Truth 0 6 30: mean interval 15, tolerance 3.75. Detection 3 is 3 from both 0 and 6:
    // one correct either way (goes to the earlier pair, truth 0). P = 1, R = 1/3,
    // F = 2·(1/3)/(4/3) = 0.5.
    const Score s = scoreKeyposes({ 3 }, { 0, 6, 30 });
    EXPECT_DOUBLE_EQ(s.tolerance, 3.75);
    EXPECT_EQ(s.correct, 1);
    EXPECT_DOUBLE_EQ(s.precision, 1.0);
    EXPECT_DOUBLE_EQ(s.recall, 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(s.f, 0.5);
    EXPECT_EQ(s.pairs[0], std::make_pair(3, 0));
}

TEST(FMeasure, MatchingMaximisesTheCorrectCountNotNearestFirst)
{
    // Truth 10 14 70: mean interval 30, tolerance 7.5. Detections 13 and 20. Nearest-first
    // would give 13-14 and leave 20 (10 from 10): 1 correct. The best one-to-one matching is
    // 13-10 (3) and 20-14 (6): 2 correct. P = 1, R = 2/3, F = 2·(2/3)/(5/3) = 0.8.
    const Score s = scoreKeyposes({ 13, 20 }, { 10, 14, 70 });
    EXPECT_EQ(s.correct, 2);
    EXPECT_DOUBLE_EQ(s.precision, 1.0);
    EXPECT_DOUBLE_EQ(s.recall, 2.0 / 3.0);
    EXPECT_NEAR(s.f, 0.8, 1e-12);
}

TEST(FMeasure, AmongEqualCountsTheSmallestTotalDistance)
{
    // Truth 10 16 46: mean 18, tolerance 4.5. Detections 12 and 13 can both reach 10 and 16.
    // 12-10 + 13-16 costs 2 + 3 = 5; 12-16 + 13-10 costs 4 + 3 = 7: the first is kept.
    const Score s = scoreKeyposes({ 12, 13 }, { 10, 16, 46 });
    const std::vector<std::pair<int, int>> pairs { { 12, 10 }, { 13, 16 } };
    EXPECT_EQ(s.pairs, pairs);
}

TEST(FMeasure, EmptyDetections)
{
    // Nothing detected: P = 0 by convention (no correct detection), R = 0/2 = 0, F = 0.
    const Score s = scoreKeyposes({}, { 10, 30 });
    EXPECT_EQ(s.detectedInSpan, 0);
    EXPECT_EQ(s.correct, 0);
    EXPECT_DOUBLE_EQ(s.precision, 0.0);
    EXPECT_DOUBLE_EQ(s.recall, 0.0);
    EXPECT_DOUBLE_EQ(s.f, 0.0);
}

TEST(FMeasure, EmptyTruth)
{
    // No truth: the tolerance and the span must be given. Detection 5 inside [0, 10]:
    // 1 in span, 0 correct: P = 0/1, R = 0 by convention, F = 0.
    EXPECT_THROW(scoreKeyposes({ 5 }, {}), AnalysisError);
    ScoreOptions o;
    o.tolerance = 3.0;
    EXPECT_THROW(scoreKeyposes({ 5 }, {}, o), AnalysisError);
    o.span = FrameSpan { 0, 10 };
    const Score s = scoreKeyposes({ 5, 11 }, {}, o);
    EXPECT_EQ(s.detectedInSpan, 1);
    EXPECT_DOUBLE_EQ(s.precision, 0.0);
    EXPECT_DOUBLE_EQ(s.recall, 0.0);
    EXPECT_DOUBLE_EQ(s.f, 0.0);
}

TEST(FMeasure, GivenSpanIsInclusive)
{
    // Truth 10 30, tolerance 5, span [10, 30] given. Detection 8 is before the span (left out,
    // though it would match 10); 30 is on its end (counted, correct). P = 1/1, R = 1/2, F = 2/3.
    ScoreOptions o;
    o.span = FrameSpan { 10, 30 };
    const Score s = scoreKeyposes({ 8, 30 }, { 10, 30 }, o);
    EXPECT_EQ(s.detectedInSpan, 1);
    EXPECT_DOUBLE_EQ(s.precision, 1.0);
    EXPECT_DOUBLE_EQ(s.recall, 0.5);
    EXPECT_NEAR(s.f, 2.0 / 3.0, 1e-12);
}

TEST(FMeasure, PerfectAndDuplicateFrames)
{
    // Duplicated frames count once: detections {10, 10, 30} are two, both exact.
    const Score s = scoreKeyposes({ 10, 10, 30 }, { 30, 10 });
    EXPECT_EQ(s.detected, 2);
    EXPECT_DOUBLE_EQ(s.f, 1.0);
}

// Brute force: every one-to-one assignment, best (count, then −Σ|d − t|). A second path.
std::pair<int, int> bruteForce(
    const std::vector<int>& det, const std::vector<int>& truth, double tol)
{
    std::pair<int, int> best { 0, 0 }; // count, cost
    std::vector<bool> used(truth.size(), false);
    std::function<void(size_t, int, int)> go = [&](size_t i, int count, int cost) {
        if (i == det.size()) {
            if (count > best.first || (count == best.first && cost < best.second))
                best = { count, cost };
            return;
        }
        go(i + 1, count, cost);
        for (size_t j = 0; j < truth.size(); ++j)
            if (!used[j] && std::abs(det[i] - truth[j]) < tol) {
                used[j] = true;
                go(i + 1, count + 1, cost + std::abs(det[i] - truth[j]));
                used[j] = false;
            }
    };
    go(0, 0, 0);
    return best;
}

TEST(FMeasure, AgreesWithBruteForceOnRandomSets)
{
    std::mt19937 rng(8);
    for (int trial = 0; trial < 2000; ++trial) {
        std::uniform_int_distribution<int> count(0, 6), frame(0, 60);
        std::vector<int> det(count(rng)), truth(2 + count(rng) % 5);
        for (int& d : det)
            d = frame(rng);
        for (int& t : truth)
            t = frame(rng);
        std::sort(det.begin(), det.end());
        det.erase(std::unique(det.begin(), det.end()), det.end());
        std::sort(truth.begin(), truth.end());
        truth.erase(std::unique(truth.begin(), truth.end()), truth.end());
        if (truth.size() < 2)
            continue;
        ScoreOptions o;
        o.tolerance = 1.0 + trial % 9;
        o.span = FrameSpan { 0, 60 };
        const Score s = scoreKeyposes(det, truth, o);
        int cost = 0;
        for (auto [d, t] : s.pairs) {
            EXPECT_LT(std::abs(d - t), *o.tolerance);
            cost += std::abs(d - t);
        }
        const auto [bestCount, bestCost] = bruteForce(det, truth, *o.tolerance);
        ASSERT_EQ(s.correct, bestCount) << "trial " << trial;
        ASSERT_EQ(cost, bestCost) << "trial " << trial;
    }
}

} // namespace
} // namespace keypose
