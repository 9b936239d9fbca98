// Local minima: plateaus, ends, shelves, and random arrays against a brute-force definition.
#include "core/signal/extrema.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace keypose {
namespace {

std::vector<int> minima(std::vector<double> x) { return localMinima(x); }

// Brute force straight from the definition: for each index i, find the maximal run of values
// equal to x[i]; it is a minimum iff it touches neither end and both outside neighbours are
// higher; report its lower middle once.
std::vector<int> bruteMinima(const std::vector<double>& x)
{
    std::vector<int> out;
    const int n = static_cast<int>(x.size());
    for (int i = 0; i < n; ++i) {
        int a = i, b = i;
        while (a > 0 && x[a - 1] == x[i])
            --a;
        while (b + 1 < n && x[b + 1] == x[i])
            ++b;
        if (a == 0 || b == n - 1)
            continue;
        if (x[a - 1] > x[i] && x[b + 1] > x[i] && i == (a + b) / 2)
            out.push_back(i);
    }
    return out;
}

TEST(LocalMinima, Simple) { EXPECT_EQ(minima({3, 1, 2, 0, 5}), (std::vector<int>{1, 3})); }

TEST(LocalMinima, OddPlateauMiddle) { EXPECT_EQ(minima({3, 1, 1, 1, 2}), (std::vector<int>{2})); }

TEST(LocalMinima, EvenPlateauLowerMiddle)
{
    EXPECT_EQ(minima({3, 1, 1, 2}), (std::vector<int>{1}));
    EXPECT_EQ(minima({9, 4, 0, 0, 0, 0, 7}), (std::vector<int>{3}));
}

TEST(LocalMinima, EndsNever)
{
    EXPECT_TRUE(minima({0, 1, 2, 1, 0}).empty());
    EXPECT_EQ(minima({0, 1, 0, 1, 0}), (std::vector<int>{2}));
}

TEST(LocalMinima, RunTouchingEndNever)
{
    EXPECT_TRUE(minima({1, 1, 2, 0, 0}).empty());
    EXPECT_TRUE(minima({0, 0, 0, 1}).empty());
}

TEST(LocalMinima, ShelfIsNotMinimum) { EXPECT_EQ(minima({3, 2, 2, 1, 4}), (std::vector<int>{3})); }

TEST(LocalMinima, ConstantAndShort)
{
    EXPECT_TRUE(minima({}).empty());
    EXPECT_TRUE(minima({1}).empty());
    EXPECT_TRUE(minima({2, 1}).empty());
    EXPECT_TRUE(minima({5, 5, 5, 5, 5}).empty());
    EXPECT_EQ(minima({2, 1, 2}), (std::vector<int>{1}));
    EXPECT_TRUE(minima({1, 2, 1}).empty());
}

TEST(LocalMinima, RandomAgainstBruteForce)
{
    std::mt19937 rng(42);
    for (int trial = 0; trial < 2000; ++trial) {
        const int n = std::uniform_int_distribution<int>(0, 25)(rng);
        const int levels = std::uniform_int_distribution<int>(1, 5)(rng);  // few: many plateaus
        std::vector<double> x(n);
        for (double& v : x)
            v = std::uniform_int_distribution<int>(0, levels)(rng);
        ASSERT_EQ(localMinima(x), bruteMinima(x)) << "trial " << trial;
    }
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<double> x(500);
        std::normal_distribution<double> g;
        for (double& v : x)
            v = g(rng);
        ASSERT_EQ(localMinima(x), bruteMinima(x));
    }
}

// With a noise floor: the plain rule on the values with everything within ±floor read as 0.
TEST(LocalMinima, FloorAgainstBruteForceOnTheBandedValues)
{
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> level(-3, 3);
    for (int trial = 0; trial < 500; ++trial) {
        std::vector<double> x(std::uniform_int_distribution<int>(0, 25)(rng));
        for (double& v : x)
            v = level(rng) * 0.5;  // -1.5 … 1.5: many values inside a floor of 0.6
        std::vector<double> banded = x;
        for (double& v : banded)
            v = std::abs(v) <= 0.6 ? 0.0 : v;
        ASSERT_EQ(localMinima(x, 0.6), bruteMinima(banded)) << "trial " << trial;
    }
}

}  // namespace
}  // namespace keypose
