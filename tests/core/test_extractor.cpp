// The whole method on real clips: paper clips, lead-in handling, ASF/AMC vs BVH, parameters.
#include "core/formats/clip_loader.h"
#include "core/io/analysis_json.h"
#include "core/keypose/edits.h"
#include "core/keypose/extractor.h"
#include "core/model/demo_clip.h"
#include "test_support.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <unistd.h>

namespace keypose {
namespace {

Analysis analyseShared(const std::filesystem::path& path, const Params& params = {})
{
    return analyze(loadClip(path.string()), params);
}

bool contains(const Warnings& warnings, const std::string& code)
{
    return std::any_of(warnings.begin(), warnings.end(),
                       [&](const Warning& w) { return w.code == code; });
}

// The paper's walks (Table 1): ground truth 4, 5, 5, 6 heel strikes. The method is adaptive:
// on these clips it must land within one keypose of the truth.
struct PaperClip {
    const char* file;
    int groundTruth;
};
class PaperWalks : public ::testing::TestWithParam<PaperClip> {};

TEST_P(PaperWalks, KeyposeCountNearGroundTruth)
{
    KEYPOSE_REQUIRE_MOCAP(GetParam().file, path);
    const Analysis a = analyseShared(path);
    EXPECT_NEAR(static_cast<int>(a.keyposes.size()), GetParam().groundTruth, 1)
        << GetParam().file;
    EXPECT_EQ(a.scales.size(), 72u);
    EXPECT_GE(a.clustering.count, 2);
    // Keyposes of a walk are spread over the clip, one per step (~0.5 s at 120 fps).
    for (size_t i = 1; i < a.keyposes.size(); ++i)
        EXPECT_GT(a.keyposes[i] - a.keyposes[i - 1], 30);
}

INSTANTIATE_TEST_SUITE_P(Table1, PaperWalks,
                         ::testing::Values(PaperClip{"bvh/07_01.bvh", 4}, PaperClip{"bvh/07_02.bvh", 5},
                                           PaperClip{"bvh/07_03.bvh", 5}, PaperClip{"bvh/07_06.bvh", 6}),
                         [](const auto& info) {
                             return test::testName(info.param.file);
                         });

TEST(Extractor, ResultIsSelfConsistent)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Analysis a = analyseShared(path);
    ASSERT_GT(a.candidates.size(), a.keyposes.size());
    EXPECT_EQ(a.speed.size(), a.lastFrame - a.firstFrame);
    // Ranks are a permutation ordered by intensity.
    std::vector<int> order = a.ranking();
    for (size_t r = 1; r < order.size(); ++r)
        EXPECT_GE(a.candidates[order[r - 1]].intensity, a.candidates[order[r]].intensity);
    // Second path for steps 5–7: F[V, f] by single solves (Analysis::filteredSpeed), not the
    // bank. Every chain link is a minimum of that curve, its u is |F[V,f] − F[V,f/2]| there, and
    // the intensity is the sum of those recomputed u (chains run down the scales without gaps).
    std::vector<Eigen::VectorXd> fine, half;
    for (const ScaleLevel& level : a.scales) {
        fine.push_back(a.filteredSpeed(level.hz));
        half.push_back(a.filteredSpeed(level.hz / 2));
    }
    for (const Candidate& c : a.candidates) {
        double sum = 0;
        for (size_t i = 0; i < c.chain.size(); ++i) {
            EXPECT_EQ(c.chain[i].scale, static_cast<int>(i) + 1);
            const Eigen::VectorXd& f = fine[i];
            const int n = c.chain[i].frame - a.firstFrame;
            ASSERT_GT(n, 0);
            ASSERT_LT(n, f.size() - 1);
            EXPECT_LT(f[n], f[n - 1]);
            EXPECT_LE(f[n], f[n + 1]);
            sum += std::abs(f[n] - half[i][n]);
        }
        EXPECT_NEAR(sum, c.intensity, 1e-9 * std::max(1.0, sum));
    }
    // Ward on a line makes clusters that are intervals of intensity, and the deleted one holds
    // the lowest: every keypose is more intense than every dropped candidate.
    double lowestKept = INFINITY, highestDropped = -INFINITY;
    for (const Candidate& c : a.candidates) {
        if (c.keypose)
            lowestKept = std::min(lowestKept, c.intensity);
        else
            highestDropped = std::max(highestDropped, c.intensity);
    }
    EXPECT_GT(lowestKept, highestDropped);
    // A candidate is a minimum of V.
    for (const Candidate& c : a.candidates) {
        const int n = c.frame - a.firstFrame;
        ASSERT_GT(n, 0);
        ASSERT_LT(n, a.speed.size() - 1);
        EXPECT_LE(a.speed[n], a.speed[n - 1]);
        EXPECT_LE(a.speed[n], a.speed[n + 1]);
    }
}

TEST(Extractor, InsertedTPoseIsExcludedAndNumberingKept)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", daz);
    const Analysis a = analyseShared(daz);
    // The Daz-friendly conversion: T-pose at frame 0, blended out over the next frames.
    EXPECT_GE(a.leadIn, 1);
    EXPECT_LE(a.leadIn, 10);
    EXPECT_EQ(a.firstFrame, a.leadIn);
    EXPECT_TRUE(contains(a.warnings, "leadin-excluded"));
    for (int f : a.keyposes)
        EXPECT_GE(f, a.firstFrame);

    // Left in, the spike dominates the intensities: the walk collapses to fewer keyposes.
    Params keep;
    keep.leadIn = 0;
    const Analysis raw = analyseShared(daz, keep);
    EXPECT_EQ(raw.firstFrame, 0);
    EXPECT_LT(raw.keyposes.size(), a.keyposes.size());

    KEYPOSE_REQUIRE_MOCAP("bvh/131_01.bvh", max);  // 3dsMax conversion: no inserted frame
    EXPECT_EQ(analyseShared(max).leadIn, 0);
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", mb);  // MotionBuilder conversion: T-pose frame 0
    EXPECT_GE(analyseShared(mb).leadIn, 1);
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_02.amc", amc);  // the CMU original has none
    EXPECT_EQ(analyseShared(amc).leadIn, 0);
}

TEST(Extractor, LeadOutIsDetectedOnAReversedClip)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    Clip clip = loadClip(path.string());
    const Analysis forward = analyze(clip);
    clip.motion.values = clip.motion.values.colwise().reverse().eval();
    const Analysis backward = analyze(clip);
    EXPECT_EQ(backward.leadIn, 0);
    EXPECT_EQ(backward.leadOut, forward.leadIn);
    EXPECT_TRUE(contains(backward.warnings, "leadout-excluded"));
}

// The same CMU trial from the original ASF/AMC and from the Daz-friendly BVH conversion (which
// inserts a T-pose as frame 0, so BVH frame k + 1 is AMC frame k): the same keyposes, each
// within kTolerance frames (the conversion's blend out of the T-pose perturbs the first frames).
TEST(Extractor, AsfAmcAndBvhGiveTheSameKeyposes)
{
    constexpr int kTolerance = 6;  // 50 ms at 120 fps
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_02.amc", amcPath);
    KEYPOSE_REQUIRE_MOCAP("bvh/07_02.bvh", bvhPath);
    const Analysis amc = analyseShared(amcPath);
    const Analysis bvh = analyseShared(bvhPath);
    ASSERT_EQ(amc.keyposes.size(), bvh.keyposes.size());
    for (size_t i = 0; i < amc.keyposes.size(); ++i)
        EXPECT_NEAR(amc.keyposes[i] + 1, bvh.keyposes[i], kTolerance) << "keypose " << i;
}

TEST(Extractor, EveryClipInTheSharedFolderAnalyses)
{
    const auto dir = test::mocapDir();
    if (!std::filesystem::exists(dir)) {
        if (test::inCi())
            FAIL() << "missing " << dir;
        GTEST_SKIP();
    }
    int analysed = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
        const auto ext = entry.path().extension();
        if (ext != ".bvh" && ext != ".amc")
            continue;
        SCOPED_TRACE(entry.path().string());
        const Analysis a = analyseShared(entry.path());
        EXPECT_FALSE(a.keyposes.empty());
        EXPECT_EQ(a.scales.size(), 72u);
        EXPECT_TRUE(std::isfinite(a.bodyHeight) && a.bodyHeight > 0);
        ++analysed;
    }
    EXPECT_EQ(analysed, 19 + 14 + 4);
}

TEST(Extractor, ParametersChangeTheResult)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.string());
    Params fewer;
    fewer.set("fmin", "1.0");
    EXPECT_LT(analyze(clip, fewer).scales.size(), 72u);
    Params strict;
    strict.set("k", "100");  // no level can exceed the bound: one cluster, warning
    const Analysis one = analyze(clip, strict);
    EXPECT_EQ(one.clustering.count, 1);
    EXPECT_TRUE(contains(one.warnings, "one-cluster"));
    EXPECT_THROW(fewer.set("rf", "1.5"), AnalysisError);
    EXPECT_THROW(fewer.set("nonsense", "1"), AnalysisError);
    EXPECT_THROW(fewer.set("fc", "abc"), AnalysisError);
}

TEST(Extractor, LowPassAboveNyquistIsSkippedWithAWarning)
{
    KEYPOSE_REQUIRE_MOCAP("bvh-other/bandainamco_dataset-1_walk_normal_001.bvh", path);
    Params p;
    p.set("fc", "20");  // 30 fps clip: Nyquist 15 Hz
    const Analysis a = analyseShared(path, p);
    EXPECT_TRUE(contains(a.warnings, "lowpass-skipped"));
    EXPECT_FALSE(a.keyposes.empty());
}

TEST(Extractor, HeightNormalisationMakesSpeedUnitFree)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    Clip clip = loadClip(path.string());
    const Analysis a = analyze(clip);
    for (auto& o : clip.skeleton.offsets)
        o *= 2.54;  // inches to cm
    for (int j = 0; j < clip.skeleton.jointCount(); ++j)
        for (size_t c = 0; c < clip.skeleton.channels[j].size(); ++c)
            if (!isRotation(clip.skeleton.channels[j][c]))
                clip.motion.values.col(clip.skeleton.firstChannel[j] + c) *= 2.54f;
    const Analysis b = analyze(clip);
    EXPECT_NEAR(b.bodyHeight / a.bodyHeight, 2.54, 1e-9);
    EXPECT_EQ(a.keyposes, b.keyposes);
    EXPECT_NEAR(b.speed.maxCoeff(), a.speed.maxCoeff(), 1e-4 * a.speed.maxCoeff());
}

TEST(Extractor, DemoClipHasKeyposes)
{
    const Analysis a = analyze(makeDemoClip());
    EXPECT_GE(a.keyposes.size(), 4u);
}

TEST(Extractor, TinyClipsGiveAWarningNotACrash)
{
    Clip clip = makeDemoClip();
    clip.motion.values.conservativeResize(3, Eigen::NoChange);
    const Analysis a = analyze(clip);
    EXPECT_TRUE(a.keyposes.empty());
    EXPECT_TRUE(contains(a.warnings, "too-short"));
}

TEST(AnalysisJson, HoldsTheDocumentedFields)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const nlohmann::json j = toJson(analyseShared(path));
    for (const char* key : {"clip", "fps", "frames", "frame_convention", "keyposes", "candidates",
                            "clusters", "mojena_threshold", "warnings", "timings_ms"})
        EXPECT_TRUE(j.contains(key)) << key;
    ASSERT_FALSE(j["keyposes"].empty());
    for (const char* key : {"frame", "time", "intensity", "rank"})
        EXPECT_TRUE(j["keyposes"][0].contains(key)) << key;
    const auto& chain = j["candidates"][0]["chain"];
    ASSERT_FALSE(chain.empty());
    for (const char* key : {"scale_hz", "frame", "u"})
        EXPECT_TRUE(chain[0].contains(key)) << key;
    EXPECT_NEAR(j["fps"].get<double>(), 120.0, 0.01);  // Frame Time: 0.0083333
}

TEST(Edits, OverridesApplyAndRoundTrip)
{
    const std::vector<int> automatic = {10, 50, 90};
    KeyposeEdits e;
    setKeypose(e, automatic, 50, false);
    setKeypose(e, automatic, 70, true);
    setKeypose(e, automatic, 10, true);  // already automatic: no override
    EXPECT_EQ(applyEdits(automatic, e), (std::vector<int>{10, 70, 90}));
    EXPECT_EQ(e.overrides.size(), 2u);
    setKeypose(e, automatic, 50, true);  // back to automatic
    EXPECT_EQ(e.overrides.size(), 1u);

    const auto path = (std::filesystem::temp_directory_path() / "keypose_edits_test.json").string();
    saveEdits(path, "clip.bvh", e);
    EXPECT_EQ(loadEdits(path), e);
    std::filesystem::remove(path);
    EXPECT_TRUE(loadEdits(path).empty());  // missing file: no edits
    EXPECT_THROW(editsFromJsonText("{\"format\": \"keypose-edits\", \"added\": [1, \"x\"]}", "f"),
                 ParseError);
    try {
        editsFromJsonText("{\n  \"format\": \n}", "side.json");
        FAIL();
    } catch (const ParseError& err) {
        EXPECT_EQ(err.line(), 3);
    }
}

}  // namespace
}  // namespace keypose

namespace keypose {
namespace {

std::filesystem::path referenceDir()
{
    if (const char* env = std::getenv("KEYPOSE_REFERENCE_DIR"); env && *env)
        return env;
    return KEYPOSE_DEFAULT_REFERENCE_DIR;
}

// The reference implementation's body height for a clip (its own readers and rest pose), or
// NaN when python/numpy or the reference are missing.
double referenceHeight(const std::filesystem::path& clip)
{
    const auto out = std::filesystem::temp_directory_path()
                     / ("keypose_height_" + std::to_string(::getpid()) + ".json");
    const std::string cmd = "/usr/bin/python3 '" + (referenceDir() / "oracle.py").string() + "' '"
                            + clip.string() + "' --json '" + out.string() + "' --quiet";
    if (std::system(cmd.c_str()) != 0)
        return NAN;
    const double h = nlohmann::json::parse(test::readFile(out))["body_height"].get<double>();
    std::filesystem::remove(out);
    return h;
}

// Rest-pose heights in file units: Daz figure units (~150), ASF units (~25), Bandai Namco cm.
// CMU layouts against the reference's independent readers and rest pose; Bandai's rest pose
// lies along X, where the reference takes its width (docs/method.md, "Body height"): the
// path-length fallback must give an adult's height.
TEST(Extractor, BodyHeightIsPlausibleInEveryLayout)
{
    KEYPOSE_REQUIRE_MOCAP("bvh-other/bandainamco_dataset-1_walk_normal_001.bvh", bandai);
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", daz);
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", mb);
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_02.amc", asf);
    EXPECT_GT(analyseShared(bandai).bodyHeight, 130.0);
    EXPECT_LT(analyseShared(bandai).bodyHeight, 200.0);
    for (const auto& clip : {daz, mb, asf}) {
        const double ref = referenceHeight(clip);
        if (std::isnan(ref)) {
            if (test::inCi())
                FAIL() << "the reference implementation did not run (CI=true: required)";
            GTEST_SKIP() << "the reference implementation did not run";
        }
        EXPECT_NEAR(analyseShared(clip).bodyHeight, ref, 1e-6 * ref) << clip;
    }
}

}  // namespace
}  // namespace keypose
