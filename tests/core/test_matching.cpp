// Matching of minima between scales: exhaustive search on random cases, the reference's
// earliest-index tie rule, empty lists and more coarse than fine minima.
#include "core/keypose/matching.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

namespace keypose {
namespace {

struct Score {
    int matches = 0;
    long cost = 0;
};

Score score(const std::vector<int>& fine, const std::vector<int>& coarse, const std::vector<int>& link)
{
    Score s;
    for (std::size_t j = 0; j < link.size(); ++j)
        if (link[j] >= 0) {
            ++s.matches;
            s.cost += std::abs(fine[link[j]] - coarse[j]);
        }
    return s;
}

bool monotoneInjective(const std::vector<int>& link, int nFine)
{
    int last = -1;
    for (int l : link) {
        if (l < -1 || l >= nFine)
            return false;
        if (l >= 0) {
            if (l <= last)
                return false;
            last = l;
        }
    }
    return true;
}

// Exhaustive: every monotone injective partial matching, best (max matches, min cost).
void enumerate(const std::vector<int>& fine, const std::vector<int>& coarse, std::size_t j,
               int lastFine, int matches, long cost, Score& best)
{
    if (j == coarse.size()) {
        if (matches > best.matches || (matches == best.matches && cost < best.cost))
            best = {matches, cost};
        return;
    }
    enumerate(fine, coarse, j + 1, lastFine, matches, cost, best);  // drop coarse j
    for (int i = lastFine + 1; i < static_cast<int>(fine.size()); ++i)
        enumerate(fine, coarse, j + 1, i, matches + 1, cost + std::abs(fine[i] - coarse[j]), best);
}

// The reference's full-table DP (oracle.py _embed_short, ties "earliest"), written without
// the band: C over all j with +inf where infeasible.
std::vector<int> embedFull(const std::vector<int>& s, const std::vector<int>& L)
{
    const int K = static_cast<int>(s.size()), M = static_cast<int>(L.size());
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<std::vector<int>> back(K, std::vector<int>(M, 0));
    std::vector<double> c(M);
    for (int j = 0; j < M; ++j)
        c[j] = std::abs(s[0] - L[j]);
    for (int k = 1; k < K; ++k) {
        std::vector<double> pm(M), nc(M, inf);
        std::vector<int> am(M);
        for (int j = 0; j < M; ++j) {
            const double prevPm = j == 0 ? inf : pm[j - 1];
            pm[j] = std::min(prevPm, c[j]);
            am[j] = c[j] < prevPm ? j : (j == 0 ? 0 : am[j - 1]);
        }
        for (int j = 1; j < M; ++j) {
            nc[j] = std::abs(s[k] - L[j]) + pm[j - 1];
            back[k][j] = am[j - 1];
        }
        c = nc;
    }
    int j = static_cast<int>(std::min_element(c.begin(), c.end()) - c.begin());
    std::vector<int> out(K);
    for (int k = K - 1; k >= 0; --k) {
        out[k] = j;
        j = back[k][j];
    }
    return out;
}

std::vector<int> referenceMatch(const std::vector<int>& fine, const std::vector<int>& coarse)
{
    std::vector<int> link(coarse.size(), -1);
    if (fine.empty() || coarse.empty())
        return link;
    if (coarse.size() <= fine.size())
        return embedFull(coarse, fine);
    const std::vector<int> sel = embedFull(fine, coarse);
    for (std::size_t k = 0; k < sel.size(); ++k)
        link[sel[k]] = static_cast<int>(k);
    return link;
}

std::vector<int> randomSorted(std::mt19937& rng, int n, int span)
{
    std::vector<int> all(span);
    for (int i = 0; i < span; ++i)
        all[i] = i;
    std::shuffle(all.begin(), all.end(), rng);
    std::vector<int> out(all.begin(), all.begin() + n);
    std::sort(out.begin(), out.end());
    return out;
}

TEST(Matching, RandomAgainstExhaustiveAndReferenceTable)
{
    std::mt19937 rng(2024);
    int moreCoarse = 0, empty = 0;
    for (int trial = 0; trial < 600; ++trial) {
        const int n = std::uniform_int_distribution<int>(0, 7)(rng);
        const int m = std::uniform_int_distribution<int>(0, 7)(rng);
        // A small span makes equal distances (ties) common.
        const int span = std::uniform_int_distribution<int>(8, 40)(rng);
        const std::vector<int> fine = randomSorted(rng, n, span);
        const std::vector<int> coarse = randomSorted(rng, m, span);
        moreCoarse += m > n;
        empty += n == 0 || m == 0;
        const std::vector<int> link = matchLevels(fine, coarse);
        ASSERT_EQ(link.size(), coarse.size());
        ASSERT_TRUE(monotoneInjective(link, n)) << "trial " << trial;
        Score best;
        enumerate(fine, coarse, 0, -1, 0, 0, best);
        const Score got = score(fine, coarse, link);
        ASSERT_EQ(got.matches, std::min(n, m)) << "trial " << trial;
        ASSERT_EQ(got.matches, best.matches) << "trial " << trial;
        ASSERT_EQ(got.cost, best.cost) << "trial " << trial;
        ASSERT_EQ(link, referenceMatch(fine, coarse)) << "tie rule, trial " << trial;
    }
    EXPECT_GT(moreCoarse, 100);
    EXPECT_GT(empty, 50);
}

TEST(Matching, LongerListsAgainstReferenceTable)
{
    std::mt19937 rng(7);
    for (int trial = 0; trial < 50; ++trial) {
        const int n = std::uniform_int_distribution<int>(1, 120)(rng);
        const int m = std::uniform_int_distribution<int>(1, 120)(rng);
        const std::vector<int> fine = randomSorted(rng, n, 400);
        const std::vector<int> coarse = randomSorted(rng, m, 400);
        ASSERT_EQ(matchLevels(fine, coarse), referenceMatch(fine, coarse)) << trial;
    }
}

// Exhaustive with the bound: only links within `gap` are allowed.
void enumerateGated(const std::vector<int>& fine, const std::vector<int>& coarse, int gap,
                    std::size_t j, int lastFine, int matches, long cost, Score& best)
{
    if (j == coarse.size()) {
        if (matches > best.matches || (matches == best.matches && cost < best.cost))
            best = {matches, cost};
        return;
    }
    enumerateGated(fine, coarse, gap, j + 1, lastFine, matches, cost, best);
    for (int i = lastFine + 1; i < static_cast<int>(fine.size()); ++i)
        if (std::abs(fine[i] - coarse[j]) <= gap)
            enumerateGated(fine, coarse, gap, j + 1, i, matches + 1,
                           cost + std::abs(fine[i] - coarse[j]), best);
}

TEST(Matching, BoundedRandomAgainstExhaustive)
{
    std::mt19937 rng(99);
    int acted = 0;
    for (int trial = 0; trial < 600; ++trial) {
        const int n = std::uniform_int_distribution<int>(0, 7)(rng);
        const int m = std::uniform_int_distribution<int>(0, 7)(rng);
        const int span = std::uniform_int_distribution<int>(8, 60)(rng);
        const int gap = std::uniform_int_distribution<int>(1, 12)(rng);
        const std::vector<int> fine = randomSorted(rng, n, span);
        const std::vector<int> coarse = randomSorted(rng, m, span);
        int changed = 0;
        const std::vector<int> link = matchLevels(fine, coarse, gap, &changed);
        ASSERT_TRUE(monotoneInjective(link, n)) << "trial " << trial;
        for (std::size_t j = 0; j < link.size(); ++j)
            if (link[j] >= 0)
                ASSERT_LE(std::abs(fine[link[j]] - coarse[j]), gap) << "trial " << trial;
        Score best;
        enumerateGated(fine, coarse, gap, 0, -1, 0, 0, best);
        const Score got = score(fine, coarse, link);
        ASSERT_EQ(got.matches, best.matches) << "trial " << trial;
        ASSERT_EQ(got.cost, best.cost) << "trial " << trial;
        if (changed == 0)  // the bound did not act: the unbounded optimum, ties and all
            ASSERT_EQ(link, referenceMatch(fine, coarse)) << "trial " << trial;
        acted += changed > 0;
    }
    EXPECT_GT(acted, 100);  // 166 of the 600 cases exercise the bounded table
}

TEST(Matching, TiesGoToEarliestIndex)
{
    // 5 is 5 away from both 0 and 10: the earliest fine index wins.
    EXPECT_EQ(matchLevels(std::vector<int>{0, 10}, std::vector<int>{5}), (std::vector<int>{0}));
    // (0,1), (1,2), (0,2) all cost 10: final argmin earliest (j = 1), prefix argmin earliest (0).
    EXPECT_EQ(matchLevels(std::vector<int>{0, 10, 20}, std::vector<int>{5, 15}),
              (std::vector<int>{0, 1}));
    // More coarse than fine: the fine minimum 5 takes the earliest of the equidistant 0 and 10.
    EXPECT_EQ(matchLevels(std::vector<int>{5}, std::vector<int>{0, 10}), (std::vector<int>{0, -1}));
}

TEST(Matching, HandCases)
{
    EXPECT_TRUE(matchLevels({}, {}).empty());
    EXPECT_EQ(matchLevels(std::vector<int>{1, 2}, {}), std::vector<int>{});
    EXPECT_EQ(matchLevels({}, std::vector<int>{3, 4}), (std::vector<int>{-1, -1}));
    // Order is kept even when crossing would be cheaper for one element: 9 ↔ 8 and 10 ↔ 30.
    EXPECT_EQ(matchLevels(std::vector<int>{8, 30}, std::vector<int>{9, 10}), (std::vector<int>{0, 1}));
    // A coarse minimum between two fine ones goes to the nearer.
    EXPECT_EQ(matchLevels(std::vector<int>{0, 10, 20}, std::vector<int>{12}), (std::vector<int>{1}));
    // Three coarse, two fine: the farthest coarse minimum is dropped.
    EXPECT_EQ(matchLevels(std::vector<int>{10, 20}, std::vector<int>{10, 20, 60}),
              (std::vector<int>{0, 1, -1}));
}

}  // namespace
}  // namespace keypose
