// Ward + Mojena: cases worked by hand, the n = 10 / 11 boundary of k = 2.75, ties, and random
// inputs against the O(n³) all-pairs Lance–Williams algorithm (which also checks that Ward on
// the line only merges neighbours in sorted order).
#include "core/keypose/ward_mojena.h"
#include "core/model/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <vector>

namespace keypose {
namespace {

// Naive Ward: all pairs, squared Euclidean distances, Lance–Williams update
// d(k, i∪j) = ((nk+ni) d(k,i) + (nk+nj) d(k,j) − nk d(i,j)) / (nk+ni+nj).
// Ties: the lexicographically first (i, j) among live clusters. Returns the fusion levels and
// the partition (labels by first appearance) after every number of fusions.
struct Naive {
    std::vector<double> levels;
    std::vector<std::vector<int>> partitions;  // partitions[t] after t fusions
};

std::vector<int> relabel(const std::vector<int>& root)
{
    std::map<int, int> seen;
    std::vector<int> out(root.size());
    for (std::size_t i = 0; i < root.size(); ++i)
        out[i] = seen.emplace(root[i], static_cast<int>(seen.size())).first->second;
    return out;
}

Naive naiveWard(const std::vector<double>& x)
{
    const int n = static_cast<int>(x.size());
    std::vector<std::vector<double>> d(n, std::vector<double>(n));
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            d[i][j] = (x[i] - x[j]) * (x[i] - x[j]);
    std::vector<double> size(n, 1.0);
    std::vector<bool> live(n, true);
    std::vector<int> root(n);
    for (int i = 0; i < n; ++i)
        root[i] = i;
    Naive out;
    out.partitions.push_back(relabel(root));
    for (int step = 0; step + 1 < n; ++step) {
        int bi = -1, bj = -1;
        double best = std::numeric_limits<double>::infinity();
        for (int i = 0; i < n; ++i)
            for (int j = i + 1; j < n; ++j)
                if (live[i] && live[j] && d[i][j] < best) {
                    best = d[i][j];
                    bi = i;
                    bj = j;
                }
        out.levels.push_back(best);
        for (int k = 0; k < n; ++k) {
            if (!live[k] || k == bi || k == bj)
                continue;
            const double nk = size[k], ni = size[bi], nj = size[bj];
            d[k][bi] = d[bi][k] = ((nk + ni) * d[k][bi] + (nk + nj) * d[k][bj] - nk * best) / (nk + ni + nj);
        }
        size[bi] += size[bj];
        live[bj] = false;
        for (int& r : root)
            if (r == bj)
                r = bi;
        out.partitions.push_back(relabel(root));
    }
    return out;
}

double sampleMean(const std::vector<double>& a)
{
    double s = 0.0;
    for (double v : a)
        s += v;
    return s / a.size();
}

double sampleSd(const std::vector<double>& a)
{
    const double m = sampleMean(a);
    double s = 0.0;
    for (double v : a)
        s += (v - m) * (v - m);
    return std::sqrt(s / (a.size() - 1));
}

TEST(WardMojena, HandWorkedSixValues)
{
    // {0, 0, 1, 10, 11, 30}, α = 2·na·nb/(na+nb)·(ma − mb)²:
    //   {0}+{0}: 0;  {10}+{11}: 1;  {0,0}+{1}: 2·2·1/3·1² = 4/3;
    //   {0,0,1} (mean 1/3) + {10,11} (mean 10.5): 2·3·2/5·(61/6)² = 2.4·3721/36 = 248.0667;
    //   {0,0,1,10,11} (mean 4.4) + {30}: 2·5·1/6·25.6² = 1092.2667.
    const std::vector<double> x = {0, 0, 1, 10, 11, 30};
    const std::vector<double> expected = {0.0, 1.0, 4.0 / 3.0, 2.4 * 3721.0 / 36.0,
                                          10.0 / 6.0 * 25.6 * 25.6};
    const WardMojena w = wardMojena(x);
    ASSERT_EQ(w.fusionLevels.size(), 5u);
    for (int j = 0; j < 5; ++j)
        EXPECT_NEAR(w.fusionLevels[j], expected[j], 1e-9 * (1.0 + expected[j])) << j;
    // 5 levels: the largest z-score is 4/√5 = 1.79 < 2.75, so one cluster, and the note says so.
    EXPECT_EQ(w.clusters, 1);
    EXPECT_EQ(w.stopStage, 5);
    EXPECT_EQ(w.labels, (std::vector<int>(6, 0)));
    EXPECT_NEAR(w.threshold, sampleMean(expected) + 2.75 * sampleSd(expected), 1e-6);
    EXPECT_FALSE(w.note.empty());
    // With k = 1: threshold = 268.53 + 472.77 = 741.3; α_5 = 1092.27 exceeds it, α_4 does not,
    // so the partition after 4 fusions: {0, 0, 1, 10, 11} | {30}.
    const WardMojena w1 = wardMojena(x, 1.0);
    EXPECT_NEAR(w1.threshold, sampleMean(expected) + sampleSd(expected), 1e-6);
    EXPECT_EQ(w1.stopStage, 4);
    EXPECT_EQ(w1.clusters, 2);
    EXPECT_EQ(w1.labels, (std::vector<int>{0, 0, 0, 0, 0, 1}));
    EXPECT_TRUE(w1.note.empty());
}

TEST(WardMojena, SquaredLevelsNotHeights)
{
    // {0, 1, 3, 7, 15}, k = 1: {0}+{1}: 1; {0,1}(0.5)+{3}: 2·2/3·2.5² = 25/3;
    // {0,1,3}(4/3)+{7}: 2·3/4·(17/3)² = 48.1667; +{15}: 2·4/5·(15 − 11/4)² = 240.1.
    // mean 74.4, sd 111.2, threshold 185.6: only α_4 exceeds -> {0,1,3,7} | {15}.
    const WardMojena w = wardMojena(std::vector<double>{0, 1, 3, 7, 15}, 1.0);
    const std::vector<double> lv = {1.0, 25.0 / 3.0, 1.5 * 289.0 / 9.0, 1.6 * 12.25 * 12.25};
    ASSERT_EQ(w.fusionLevels.size(), 4u);
    for (int j = 0; j < 4; ++j)
        EXPECT_NEAR(w.fusionLevels[j], lv[j], 1e-9 * lv[j]);
    EXPECT_NEAR(w.threshold, sampleMean(lv) + sampleSd(lv), 1e-9);
    EXPECT_EQ(w.clusters, 2);
    EXPECT_EQ(w.labels, (std::vector<int>{0, 0, 0, 0, 1}));

    // {0, 2, 3, 5}, k = 1, where the conventions part: {2}+{3}: 1; {0}+{2,3}: 2·2/3·2.5² = 25/3
    // (tied with {2,3}+{5}; the leftmost pair goes first, as scipy does for this input order);
    // {0,2,3}(5/3)+{5}: 2·3/4·(10/3)² = 50/3. Squared: mean 8.667, sd 7.839, threshold 16.51
    // < 16.67 -> 2 clusters {0,2,3} | {5}. On scipy's heights (1, 2.887, 4.082: threshold 4.21)
    // nothing exceeds and it would be one cluster.
    const WardMojena t = wardMojena(std::vector<double>{0, 2, 3, 5}, 1.0);
    const std::vector<double> tv = {1.0, 25.0 / 3.0, 50.0 / 3.0};
    for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(t.fusionLevels[j], tv[j], 1e-12 * tv[j]);
    EXPECT_NEAR(t.threshold, 16.50531734420323, 1e-9);
    EXPECT_EQ(t.clusters, 2);
    EXPECT_EQ(t.labels, (std::vector<int>{0, 0, 0, 1}));
}

TEST(WardMojena, BoundaryElevenCanSplitTenCannot)
{
    // m = n − 1 levels, one outlier: its z-score is (m − 1)/√m: 9/√10 = 2.846 > 2.75 for n = 11,
    // 8/3 = 2.667 < 2.75 for n = 10.
    std::vector<double> eleven(10, 0.0);
    eleven.push_back(1.0);
    const WardMojena w11 = wardMojena(eleven);
    EXPECT_EQ(w11.clusters, 2);
    EXPECT_EQ(w11.stopStage, 9);
    std::vector<int> expected(10, 0);
    expected.push_back(1);
    EXPECT_EQ(w11.labels, expected);

    std::vector<double> ten(9, 0.0);
    ten.push_back(1.0);
    const WardMojena w10 = wardMojena(ten);
    EXPECT_EQ(w10.clusters, 1);
    EXPECT_NE(w10.note.find("no level can exceed"), std::string::npos) << w10.note;

    // The same without exact ties: ten close values and one far.
    std::vector<double> spread;
    for (int i = 0; i < 10; ++i)
        spread.push_back(1e-3 * i);
    spread.push_back(100.0);
    EXPECT_EQ(wardMojena(spread).clusters, 2);
    spread.erase(spread.begin());
    EXPECT_EQ(wardMojena(spread).clusters, 1);
}

TEST(WardMojena, FewValues)
{
    for (int n : {0, 1, 2}) {
        const std::vector<double> x(n, 3.0);
        const WardMojena w = wardMojena(x);
        EXPECT_EQ(w.clusters, n == 0 ? 0 : 1);
        EXPECT_TRUE(std::isnan(w.threshold));
        EXPECT_FALSE(w.note.empty());
        EXPECT_EQ(w.labels, std::vector<int>(n, 0));
    }
    const WardMojena c = wardMojena(std::vector<double>(20, 1.0));  // all equal: all α = 0
    EXPECT_EQ(c.clusters, 1);
    EXPECT_THROW(wardMojena(std::vector<double>{1.0, std::nan(""), 2.0}), AnalysisError);
}

TEST(WardMojena, LabelsByFirstAppearance)
{
    // Input order 50, 0, 51, 1, ... : the cluster of the first value is label 0.
    std::vector<double> x;
    for (int i = 0; i < 12; ++i) {
        x.push_back(50.0 + i * 0.01);
        x.push_back(i * 0.01);
    }
    const WardMojena w = wardMojena(x);
    ASSERT_EQ(w.clusters, 2);
    for (int i = 0; i < 24; ++i)
        EXPECT_EQ(w.labels[i], i % 2) << i;
}

TEST(WardMojena, RandomAgainstNaiveLanceWilliams)
{
    std::mt19937 rng(99);
    for (int trial = 0; trial < 300; ++trial) {
        const int n = std::uniform_int_distribution<int>(3, 40)(rng);
        std::vector<double> x(n);
        std::exponential_distribution<double> e(1.0);
        for (double& v : x)
            v = trial % 3 == 0 ? e(rng) * e(rng) : std::uniform_real_distribution<double>(0, 5)(rng);
        const Naive ref = naiveWard(x);
        const double k = std::uniform_real_distribution<double>(0.3, 3.0)(rng);
        const WardMojena w = wardMojena(x, k);
        ASSERT_EQ(w.fusionLevels.size(), ref.levels.size());
        for (std::size_t j = 0; j < ref.levels.size(); ++j)
            ASSERT_NEAR(w.fusionLevels[j], ref.levels[j], 1e-9 * (1.0 + ref.levels[j]))
                << "trial " << trial << " level " << j;
        // The chosen partition agrees (values are distinct, so no ties).
        ASSERT_EQ(w.labels, ref.partitions[w.stopStage]) << "trial " << trial;
        ASSERT_EQ(w.clusters, n - w.stopStage);
        double thr = sampleMean(ref.levels) + k * sampleSd(ref.levels);
        int stop = n - 1;
        for (int j = 0; j < n - 1; ++j)
            if (ref.levels[j] > thr) {
                stop = j;
                break;
            }
        ASSERT_EQ(w.stopStage, stop) << "trial " << trial;
    }
}

TEST(WardMojena, TiesAgainstNaiveLanceWilliams)
{
    // Small integers: many equal values and equal distances. Which of two tied merges goes
    // first can change the later levels, so the input is sorted: then the naive rule (first
    // (i, j) in index order) and the adjacent-pair heap (leftmost pair) make the same choice,
    // and the whole result must agree.
    std::mt19937 rng(5);
    for (int trial = 0; trial < 300; ++trial) {
        const int n = std::uniform_int_distribution<int>(3, 30)(rng);
        std::vector<double> x(n);
        for (double& v : x)
            v = std::uniform_int_distribution<int>(0, 6)(rng);
        std::sort(x.begin(), x.end());
        const Naive ref = naiveWard(x);
        const WardMojena w = wardMojena(x, 1.0);
        ASSERT_EQ(w.labels, ref.partitions[w.stopStage]) << "trial " << trial;
        for (std::size_t j = 0; j < ref.levels.size(); ++j)
            ASSERT_NEAR(w.fusionLevels[j], ref.levels[j], 1e-9 * (1.0 + ref.levels[j]))
                << "trial " << trial << " level " << j;
        // Clusters are intervals of the sorted values: no value lies strictly inside another
        // cluster's range.
        std::vector<double> lo(w.clusters, 1e300), hi(w.clusters, -1e300);
        for (int i = 0; i < n; ++i) {
            lo[w.labels[i]] = std::min(lo[w.labels[i]], x[i]);
            hi[w.labels[i]] = std::max(hi[w.labels[i]], x[i]);
        }
        for (int i = 0; i < n; ++i)
            for (int c = 0; c < w.clusters; ++c)
                if (c != w.labels[i])
                    ASSERT_FALSE(x[i] > lo[c] && x[i] < hi[c]) << "trial " << trial;
    }
}

TEST(WardMojena, TenThousandValuesFast)
{
    std::mt19937 rng(3);
    std::vector<double> x(10000);
    std::exponential_distribution<double> e(1.0);
    for (double& v : x)
        v = e(rng);
    for (int i = 0; i < 3000; ++i)
        x[i] = 0.0;  // many zero intensities, as in real clips
    const auto t0 = std::chrono::steady_clock::now();
    const WardMojena w = wardMojena(x);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(seconds, 0.5);
    EXPECT_EQ(w.fusionLevels.size(), 9999u);
    EXPECT_GE(w.clusters, 2);
    for (std::size_t j = 1; j < w.fusionLevels.size(); ++j)
        ASSERT_GE(w.fusionLevels[j], w.fusionLevels[j - 1] * (1 - 1e-12)) << "monotone";
}

}  // namespace
}  // namespace keypose
