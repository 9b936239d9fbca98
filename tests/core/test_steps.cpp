// The method's steps, each alone (core/keypose/*.h): noise floor, chains on hand-made levels,
// the link bound, selection (two clusters and the one-cluster fallback), the lead-in rule.
#include "core/keypose/chains.h"
#include "core/keypose/lead_trim.h"
#include "core/keypose/matching.h"
#include "core/keypose/selection.h"
#include "core/keypose/speed_stream.h"
#include "core/signal/extrema.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace keypose {
namespace {

bool contains(const Warnings& warnings, const std::string& code)
{
    return std::any_of(warnings.begin(), warnings.end(),
                       [&](const Warning& w) { return w.code == code; });
}

TEST(NoiseFloor, RoundoffUnderTheFloorMakesNoMinimum)
{
    // Roundoff-sized wiggles (1e-14) in a held stretch: plain minima everywhere, none with the
    // floor; the stretch is one run touching the end.
    std::vector<double> x = {3, 2, 1, 0.5};
    for (int i = 0; i < 50; ++i)
        x.push_back(1e-14 * ((i * 7) % 5));
    EXPECT_GT(localMinima(x).size(), 5u);
    EXPECT_TRUE(localMinima(x, 1e-6).empty());
    // The same stretch between two movements is one flat bottom: one minimum, at its middle.
    std::vector<double> y = x;
    y.push_back(0.5);
    y.push_back(2.0);
    EXPECT_EQ(localMinima(y, 1e-6), (std::vector<int>{(4 + 53) / 2}));
    // Above the floor nothing changes.
    const std::vector<double> z = {3, 1, 2, 0.5, 5, 4, 6};
    EXPECT_EQ(localMinima(z, 1e-6), localMinima(z));
}

TEST(NoiseFloor, ScalesWithTheSpeedUnitAndTheMeanSpeed)
{
    Eigen::VectorXd v = Eigen::VectorXd::Constant(100, 2.0);
    EXPECT_DOUBLE_EQ(noiseFloor(v, 1.0), 2e-6);   // the mean dominates
    EXPECT_DOUBLE_EQ(noiseFloor(v, 150.0), 1.5e-4);  // file units: the height dominates
    EXPECT_DOUBLE_EQ(noiseFloor(Eigen::VectorXd::Zero(10), 1.0), 1e-6);
}

// Hand-made levels at 120 fps: candidates at samples 10, 50, 90; the first level moves each by
// one sample, the second loses the middle one, the third has one minimum far from any.
TEST(Chains, HandMadeLevels)
{
    const double dt = 1.0 / 120.0;
    const std::vector<int> cand = {10, 50, 90};
    std::vector<std::vector<int>> at = {{11, 51, 91}, {12, 92}, {200}};
    std::vector<ScaleLevel> levels(3);
    const double hz[3] = {8.0, 7.6, 7.22};
    const std::vector<std::vector<double>> u = {{1.0, 2.0, 4.0}, {0.5, 0.25}, {9.0}};
    for (int i = 0; i < 3; ++i) {
        levels[i].hz = hz[i];
        levels[i].u = u[i];
        for (int s : at[i])
            levels[i].minima.push_back(s + 100);  // frames = samples + firstFrame 100
    }
    std::vector<Candidate> c(3);
    const int cut = buildChains(cand, at, levels, c, dt);
    EXPECT_DOUBLE_EQ(c[0].intensity, 1.0 + 0.5);
    EXPECT_DOUBLE_EQ(c[1].intensity, 2.0);
    EXPECT_DOUBLE_EQ(c[2].intensity, 4.0 + 0.25);
    ASSERT_EQ(c[2].chain.size(), 2u);
    EXPECT_EQ(c[2].chain[1].scale, 2);
    EXPECT_EQ(c[2].chain[1].frame, 192);
    EXPECT_EQ(levels[1].candidate, (std::vector<int>{0, 2}));
    // 200 is 108 samples from 92, the nearest; the bound at 7.22 Hz is ⌈0.25/7.22·120⌉ = 5.
    EXPECT_EQ(linkBound(7.22, dt), 5);
    EXPECT_EQ(levels[2].candidate, (std::vector<int>{-1}));
    EXPECT_EQ(cut, 1);
}

TEST(Matching, TheBoundKeepsLinksShort)
{
    // Unbounded, monotone and one-to-one, the optimum must pair 40 with 10 and 100 with 60
    // (cost 70). Within 35 only 40–10 (30) and 40–60 (20) are allowed: one link, the cheaper.
    const std::vector<int> fine = {10, 60};
    const std::vector<int> coarse = {40, 100};
    EXPECT_EQ(matchLevels(fine, coarse), (std::vector<int>{0, 1}));
    int changed = 0;
    EXPECT_EQ(matchLevels(fine, coarse, 35, &changed), (std::vector<int>{1, -1}));
    EXPECT_EQ(changed, 2);
    // Nothing within the bound: no link.
    changed = 0;
    EXPECT_EQ(matchLevels(std::vector<int>{50}, std::vector<int>{0, 200}, 10, &changed),
              (std::vector<int>{-1, -1}));
    EXPECT_EQ(changed, 1);
    // Every link within the bound: the unbounded optimum, unchanged.
    changed = 0;
    EXPECT_EQ(matchLevels(fine, std::vector<int>{12, 58}, 5, &changed), (std::vector<int>{0, 1}));
    EXPECT_EQ(changed, 0);
}

TEST(Matching, ANewMinimumDoesNotShiftEveryChain)
{
    // As on 135_06.amc at 6.9 Hz: the coarser level gains a minimum at the start (40) and loses
    // the last (500). Unbounded, every coarse minimum must take a distinct fine one, so each
    // chain moves to its neighbour's minimum (100 frames away). Bounded, 40 starts no chain and
    // the others stay in place.
    const std::vector<int> fine = {100, 200, 300, 400, 500};
    const std::vector<int> coarse = {40, 100, 200, 300, 400};
    EXPECT_EQ(matchLevels(fine, coarse), (std::vector<int>{0, 1, 2, 3, 4}));
    int changed = 0;
    EXPECT_EQ(matchLevels(fine, coarse, 30, &changed), (std::vector<int>{-1, 0, 1, 2, 3}));
    EXPECT_EQ(changed, 5);
}

Candidate withIntensity(double u)
{
    Candidate c;
    c.intensity = u;
    return c;
}

TEST(Selection, TwoClustersByHand)
{
    // Ten near-zero intensities and two at 10: every fusion level is tiny except the last one
    // (2·10·2/12 · 10² ≈ 333), whose z-score over 11 levels is ≈ (11 − 1)/√11 = 3.02 > 2.75.
    // So two clusters; the low one is deleted and the keyposes are exactly the two at 10.
    std::vector<Candidate> c;
    for (double u : {0.0, 0.01, 10.0, 0.02, 0.0, 0.01, 0.03, 10.0, 0.0, 0.02, 0.01, 0.0})
        c.push_back(withIntensity(u));
    Warnings w;
    const Clustering cl = selectKeyposes(c, 2.75, w);
    EXPECT_EQ(cl.count, 2);
    EXPECT_TRUE(w.empty());
    std::vector<int> kept;
    for (int i = 0; i < static_cast<int>(c.size()); ++i)
        if (c[i].keypose)
            kept.push_back(i);
    EXPECT_EQ(kept, (std::vector<int>{2, 7}));
    EXPECT_EQ(c[2].rank, 1);  // ties by earlier frame
    EXPECT_EQ(c[7].rank, 2);
}

TEST(Selection, OneClusterFallbackKeepsEveryPositiveIntensity)
{
    // Five candidates cannot split with k = 2.75 ((m − 1)/√m = 1.5 for m = 4 levels).
    std::vector<Candidate> c;
    for (double u : {0.0, 1.0, 2.0, 0.0, 3.0})
        c.push_back(withIntensity(u));
    Warnings w;
    const Clustering cl = selectKeyposes(c, 2.75, w);
    EXPECT_EQ(cl.count, 1);
    EXPECT_EQ(cl.deletedCluster, -1);
    EXPECT_TRUE(contains(w, "one-cluster"));
    const std::vector<bool> expected = {false, true, true, false, true};
    for (std::size_t i = 0; i < c.size(); ++i)
        EXPECT_EQ(c[i].keypose, expected[i]) << i;
    std::vector<Candidate> none;
    Warnings w2;
    selectKeyposes(none, 2.75, w2);
    EXPECT_TRUE(contains(w2, "no-candidates"));
}

// A series of 16 joints × 3 whose rows move by `step(n)` per frame along one axis.
Eigen::MatrixXd seriesWithSteps(const std::vector<double>& steps)
{
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(static_cast<int>(steps.size()) + 1, 48);
    for (std::size_t n = 0; n < steps.size(); ++n) {
        s.row(n + 1) = s.row(n);
        s(n + 1, 0) += steps[n];
    }
    return s;
}

TEST(LeadTrim, SpikeAtTheStartIsExcludedUpToTheSettle)
{
    // 120 fps: a jump of 50 (T-pose), two blend steps of 8 and 3, then steady motion of 1.
    std::vector<double> steps = {50, 8, 3};
    steps.resize(800, 1.0);
    EXPECT_EQ(detectLeadTrim(seriesWithSteps(steps), 1.0 / 120).leadIn, 3);
    // No spike: nothing.
    EXPECT_EQ(detectLeadTrim(seriesWithSteps(std::vector<double>(800, 1.0)), 1.0 / 120).leadIn, 0);
}

TEST(LeadTrim, AHoldDoesNotMakeRealMotionASpike)
{
    // 100 moving frames then a perfect hold of 500: the median of every sample is 0, but the
    // moving median is 1 and the first samples are ordinary motion.
    std::vector<double> steps(100, 1.0);
    steps.resize(600, 0.0);
    const LeadTrim t = detectLeadTrim(seriesWithSteps(steps), 1.0 / 120);
    EXPECT_EQ(t.leadIn, 0);
    EXPECT_EQ(t.leadOut, 0);
}

TEST(LeadTrim, TheMaximumIsATime)
{
    // A long decay after the jump: excluded up to 0.25 s, i.e. 30 frames at 120 fps, 60 at 240.
    for (double fps : {120.0, 240.0}) {
        std::vector<double> steps(100, 30.0);
        steps.resize(3000, 1.0);
        EXPECT_EQ(detectLeadTrim(seriesWithSteps(steps), 1.0 / fps).leadIn,
                  static_cast<int>(0.25 * fps))
            << fps;
    }
}

}  // namespace
}  // namespace keypose

#include "core/keypose/scale_levels.h"
#include "core/signal/extrema.h"
#include "core/signal/hp_filter.h"
#include "core/signal/scales.h"

#include <random>
#include <stdexcept>

namespace keypose {
namespace {

// A positive speed-like series of n samples at 120 fps: a random walk's magnitude plus a gait.
std::vector<double> longSpeed(int n)
{
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    std::vector<double> v(n);
    double w = 0;
    for (int i = 0; i < n; ++i) {
        w = 0.999 * w + 0.05 * g(rng);
        v[i] = 1.0 + std::abs(w) + 0.5 * std::sin(i / 19.0);
    }
    return v;
}

// Step 5 over 100,000+ samples takes the two-thread path; every level must equal the method's
// definition computed independently, one scale at a time (hpLowPass on a copy, minima above the
// floor, u = |F[V,f] − F[V,f/2]|, Eq. 4), bit for bit.
TEST(ScaleLevels, TheTwoThreadBankEqualsOneScaleAtATime)
{
    const std::vector<double> v = longSpeed(120000);
    const double dt = 1.0 / 120.0, floor = 1e-9;
    const std::vector<double> hz = scaleList(8.0, 0.2, 0.95);
    ASSERT_EQ(hz.size(), 72u);
    Warnings warnings;
    const BankLevels bank = scaleLevels(v, hz, dt, floor, 5, warnings);
    ASSERT_EQ(bank.levels.size(), hz.size());
    EXPECT_TRUE(warnings.empty());
    for (std::size_t i = 0; i < hz.size(); ++i) {
        std::vector<double> fine = v, half = v;
        hpLowPass(fine, hz[i], dt);
        hpLowPass(half, hz[i] / 2, dt);
        const std::vector<int> at = localMinima({fine.data(), fine.size()}, floor);
        ASSERT_EQ(bank.samples[i], at) << "scale " << i;
        ASSERT_EQ(bank.levels[i].minima.size(), at.size());
        EXPECT_EQ(bank.levels[i].hz, hz[i]);
        for (std::size_t m = 0; m < at.size(); ++m) {
            EXPECT_EQ(bank.levels[i].minima[m], at[m] + 5);
            EXPECT_EQ(bank.levels[i].u[m], std::abs(fine[at[m]] - half[at[m]])) << "scale " << i;
        }
    }
}

// Steps 2–3 over 100,000+ rows take the two-thread path: each column low-passed alone
// (hpLowPass on a copy) and V as the norm of the row difference over dt, computed here by hand.
TEST(SpeedStream, TheTwoThreadFilterEqualsColumnByColumn)
{
    const int n = 100500, cols = 48;
    Eigen::MatrixXd x(n, cols);
    for (int c = 0; c < cols; ++c) {
        const std::vector<double> y = longSpeed(n);
        for (int i = 0; i < n; ++i)
            x(i, c) = y[(i + 97 * c) % n] * (c + 1);
    }
    Eigen::MatrixXd filtered = x;
    Warnings warnings;
    const double dt = 1.0 / 120.0;
    const Eigen::VectorXd v = speedStream(filtered, 10.0, dt, warnings);
    ASSERT_EQ(v.size(), n - 1);
    std::vector<std::vector<double>> want(cols);
    for (int c = 0; c < cols; ++c) {
        want[c].assign(x.col(c).data(), x.col(c).data() + n);
        hpLowPass(want[c], 10.0, dt);
        for (int i = 0; i < n; ++i)
            ASSERT_EQ(filtered(i, c), want[c][i]) << "column " << c << " row " << i;
    }
    for (int i : { 0, 1, n / 2, n - 2 }) {
        double sum = 0;
        for (int c = 0; c < cols; ++c)
            sum += (want[c][i + 1] - want[c][i]) * (want[c][i + 1] - want[c][i]);
        EXPECT_NEAR(v[i], std::sqrt(sum) / dt, 1e-12 * std::max(1.0, v[i]));
    }
}

// A cancel (the checkpoint throws) on the two-thread path leaves as that exception, after the
// helper thread stopped — no crash, no hang, no second exception.
TEST(ScaleLevels, ACancelInTheTwoThreadBankPropagates)
{
    const std::vector<double> v = longSpeed(110000);
    Warnings warnings;
    int calls = 0;
    EXPECT_THROW(scaleLevels(v, scaleList(8.0, 0.2, 0.95), 1.0 / 120.0, 1e-9, 0, warnings,
                             [&](double done) {
                                 ++calls;
                                 if (done > 0.3)
                                     throw std::runtime_error("cancelled");
                             }),
                 std::runtime_error);
    EXPECT_GE(calls, 2);
}

}  // namespace
}  // namespace keypose
