// The filter bank's scales: count, values, the fmin boundary, bad arguments.
#include "core/model/error.h"
#include "core/signal/scales.h"

#include <gtest/gtest.h>

#include <cmath>

namespace keypose {
namespace {

TEST(Scales, DefaultsGive72)
{
    const std::vector<double> fs = scaleList(8.0, 0.2, 0.95);
    ASSERT_EQ(fs.size(), 72u);
    EXPECT_EQ(fs.front(), 8.0);
    for (std::size_t i = 0; i < fs.size(); ++i)
        EXPECT_EQ(fs[i], 8.0 * std::pow(0.95, static_cast<double>(i)));  // the reference's form
    EXPECT_GE(fs.back(), 0.2);
    EXPECT_LT(fs.back() * 0.95, 0.2);
    // No f/2 coincides with a bank frequency (METHOD.md: 144 distinct solves).
    for (double f : fs)
        for (double g : fs)
            EXPECT_NE(f / 2.0, g);
}

TEST(Scales, BoundaryIsInclusive)
{
    // fmin exactly equal to a computed f_i keeps it.
    const double f4 = 8.0 * std::pow(0.5, 4.0);
    EXPECT_EQ(scaleList(8.0, f4, 0.5).size(), 5u);
    EXPECT_EQ(scaleList(8.0, std::nextafter(f4, 1.0), 0.5).size(), 4u);
    EXPECT_EQ(scaleList(2.0, 2.0, 0.9), (std::vector<double>{2.0}));
    // 0.95^i never hits 0.2/8 exactly: the last kept value is the last one >= fmin.
    const std::vector<double> fs = scaleList(1.0, 0.5, 0.95);
    EXPECT_EQ(fs.size(), 14u);  // 0.95^13 = 0.513, 0.95^14 = 0.488
}

TEST(Scales, BadArguments)
{
    EXPECT_THROW(scaleList(0.0, 0.2, 0.95), AnalysisError);
    EXPECT_THROW(scaleList(8.0, 0.0, 0.95), AnalysisError);
    EXPECT_THROW(scaleList(8.0, 9.0, 0.95), AnalysisError);
    EXPECT_THROW(scaleList(8.0, 0.2, 1.0), AnalysisError);
    EXPECT_THROW(scaleList(8.0, 0.2, 0.0), AnalysisError);
    EXPECT_THROW(scaleList(8.0, 0.2, -0.5), AnalysisError);
    EXPECT_THROW(scaleList(8.0, 1e-300, 0.9999), AnalysisError);  // > 10,000 scales
    EXPECT_THROW(scaleList(std::nan(""), 0.2, 0.95), AnalysisError);
}

}  // namespace
}  // namespace keypose
