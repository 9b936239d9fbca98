// The per-category presets (paper Table 4; core/evaluation/presets.h): every preset loads
// against the method table, every value says where it came from, and the layering
// defaults < preset < --set holds.
#include "core/evaluation/presets.h"

#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <stdexcept>

namespace keypose {
namespace {

bool hasMethod(const std::string& name)
{
    for (const KeyposeMethod& m : keyposeMethods())
        if (m.name == name)
            return true;
    return false;
}

TEST(Presets, TheFiveCategoriesOfTable4InItsOrder)
{
    std::vector<std::string> names;
    for (const Preset& p : presets())
        names.push_back(p.category);
    EXPECT_EQ(names,
        (std::vector<std::string> {
            "walk", "punch", "charleston", "nishimonai", "tsugaru-jinku" }));
}

TEST(Presets, EveryPresetResolvesAgainstItsMethodsParameters)
{
    for (const Preset& p : presets()) {
        std::set<std::string> covered;
        for (const MethodPreset& m : p.methods) {
            ASSERT_TRUE(hasMethod(m.method)) << p.category << ": unknown method " << m.method;
            covered.insert(m.method);
            const KeyposeMethod& method = keyposeMethod(m.method);
            // resolveSettings throws on a name the method does not have.
            const MethodSettings s = presetMethodSettings(method, &p);
            EXPECT_EQ(s.size(), method.parameters.size()) << p.category << " " << m.method;
            for (const PresetValue& v : m.values) {
                EXPECT_FALSE(v.source.empty())
                    << p.category << " " << m.method << " " << v.parameter;
                EXPECT_TRUE(std::isfinite(v.value) && v.value >= 0) << v.parameter;
                EXPECT_EQ(s.at(v.parameter), v.value);
            }
        }
        // Every method that has parameters has an entry: a new method needs its presets.
        for (const KeyposeMethod& m : keyposeMethods())
            if (!m.parameters.empty()) {
                EXPECT_TRUE(covered.count(m.name)) << p.category << " has no entry for " << m.name;
                EXPECT_EQ(presetMethodSettings(m, &p).size(), m.parameters.size());
            }
    }
}

TEST(Presets, UnknownCategoryNamesTheKnownOnes)
{
    try {
        preset("tango");
        FAIL() << "no throw";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("tsugaru-jinku"), std::string::npos) << e.what();
    }
}

TEST(Presets, DefaultsThenPresetThenOverrides)
{
    const KeyposeMethod& cs = keyposeMethod("curve-simplification");
    const Preset& charleston = preset("charleston");
    const double fromPreset = presetSettings(charleston, "curve-simplification").at("de");
    EXPECT_EQ(presetMethodSettings(cs, nullptr).at("de"), cs.parameters.at(0).value);
    EXPECT_EQ(presetMethodSettings(cs, &charleston).at("de"), fromPreset);
    EXPECT_EQ(presetMethodSettings(cs, &charleston, { { "de", 0.123 } }).at("de"), 0.123);
    EXPECT_THROW(presetMethodSettings(cs, &charleston, { { "dc", 1 } }), std::invalid_argument);
    // The adaptive method has no parameters and no entry: one setting for every category.
    EXPECT_TRUE(presetSettings(charleston, "adaptive").empty());
}

TEST(Presets, UntunedDistancesKeepTable4sRatioToTheWalk)
{
    // Table 4 reads d_e 2.8 (walk) / 2.3 (charleston) / 3.4 (tsugaru); only the walk is tuned
    // (ground truth here), the others keep the paper's ratio to it (docs/method.md, "Presets").
    const double walk = presetSettings(preset("walk"), "curve-simplification").at("de");
    EXPECT_NEAR(presetSettings(preset("charleston"), "curve-simplification").at("de"),
        walk * 2.3 / 2.8, 1e-12);
    EXPECT_NEAR(presetSettings(preset("tsugaru-jinku"), "curve-simplification").at("de"),
        walk * 3.4 / 2.8, 1e-12);
    EXPECT_NE(presetSource(preset("charleston"), "curve-simplification", "de").find("Table 4"),
        std::string::npos);
    EXPECT_NE(presetSource(preset("walk"), "curve-simplification", "de").find("sweep"),
        std::string::npos);
}

} // namespace
} // namespace keypose

namespace keypose {
namespace {

// choosePreset (moved from the CLI to core, issue 15): "" none, "auto" the category's preset
// (none and a warning for an unknown category), a name that preset, an unknown name refused.
TEST(ChoosePreset, NoneAutoOrNamed)
{
    EXPECT_EQ(choosePreset("", "walk"), nullptr);
    const Preset& first = presets().front();
    std::string warning;
    EXPECT_EQ(choosePreset("auto", first.category, &warning), &first);
    EXPECT_TRUE(warning.empty());
    EXPECT_EQ(choosePreset("auto", "no-such-category", &warning), nullptr);
    EXPECT_NE(warning.find("no-such-category"), std::string::npos);
    EXPECT_EQ(choosePreset(first.category, "anything"), &first);
    EXPECT_THROW(choosePreset("no-such-preset", "walk"), std::invalid_argument);
}

} // namespace
} // namespace keypose
