// The engine's edge cases on real clips changed at test time (issue 9): perfect holds, lead-in
// in seconds, non-finite values, frame times, bounded factor memory, cancel and progress.
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/signal/hp_filter.h"
#include "test_support.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <unistd.h>

namespace keypose {
namespace {

bool contains(const Warnings& warnings, const std::string& code)
{
    return std::any_of(warnings.begin(), warnings.end(),
                       [&](const Warning& w) { return w.code == code; });
}

// Rows [first, first + count) of a clip, then `hold` copies of the last one (or before the
// first when holdFirst): a perfect hold, as a paused or padded capture gives.
Clip withHold(const Clip& clip, int first, int count, int hold, bool holdFirst)
{
    Clip out = clip;
    const auto& v = clip.motion.values;
    out.motion.values.resize(count + hold, v.cols());
    const int moveAt = holdFirst ? hold : 0;
    out.motion.values.middleRows(moveAt, count) = v.middleRows(first, count);
    const int holdAt = holdFirst ? 0 : count;
    const int source = holdFirst ? first : first + count - 1;
    for (int i = 0; i < hold; ++i)
        out.motion.values.row(holdAt + i) = v.row(source);
    return out;
}

// One-to-one pairs within tol between two sorted frame lists (two pointers: optimal on a line).
int pairsWithin(const std::vector<int>& a, const std::vector<int>& b, int tol)
{
    std::size_t i = 0, j = 0;
    int n = 0;
    while (i < a.size() && j < b.size()) {
        if (std::abs(a[i] - b[j]) <= tol) {
            ++n, ++i, ++j;
        } else if (a[i] < b[j]) {
            ++i;
        } else {
            ++j;
        }
    }
    return n;
}

TEST(Holds, IdenticalFramesMakeNoCandidates)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.string());
    const Analysis a = analyze(withHold(clip, 100, 1, 299, false));
    ASSERT_EQ(a.frames, 300);
    EXPECT_EQ(a.candidates.size(), 0u);
    EXPECT_EQ(a.keyposes.size(), 0u);
    EXPECT_EQ(a.leadIn + a.leadOut, 0);
    EXPECT_TRUE(contains(a.warnings, "no-candidates"));
}

// 120 walking frames (07_01 after its lead-in) with and without a 400-frame hold after or
// before them: in the moving part, the same keyposes within 2 frames.
TEST(Holds, AHoldAtEitherEndKeepsTheMovingPartsKeyposes)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.string());
    const int first = analyze(clip).firstFrame;
    for (int count : {120, 300}) {
        const Analysis moving = analyze(withHold(clip, first, count, 0, false));
        ASSERT_EQ(moving.leadIn, 0) << "a walk that moves from its first frame keeps every frame";
        ASSERT_FALSE(moving.keyposes.empty());
        for (bool before : {false, true}) {
            SCOPED_TRACE(std::to_string(count)
                         + (before ? " frames after a hold" : " frames, then a hold"));
            const Analysis held = analyze(withHold(clip, first, count, 400, before));
            EXPECT_EQ(held.leadIn, 0);
            EXPECT_EQ(held.leadOut, 0);
            const int offset = before ? 400 : 0;
            std::vector<int> inMotion;
            for (int f : held.keyposes)
                if (f >= offset && f < offset + count)
                    inMotion.push_back(f - offset);
            EXPECT_EQ(static_cast<int>(inMotion.size()), static_cast<int>(moving.keyposes.size()));
            EXPECT_EQ(pairsWithin(inMotion, moving.keyposes, 2),
                      static_cast<int>(moving.keyposes.size()))
                << ::testing::PrintToString(inMotion) << " vs "
                << ::testing::PrintToString(moving.keyposes);
        }
    }
}

// Every 4th frame of a 120 fps clip is the same capture at 30 fps: the lead-in must exclude
// the same time span, to within one frame of the coarser clip.
TEST(LeadTrim, SameSpanAt30And120Fps)
{
    for (const char* file : {"bvh/07_01.bvh", "bvh/05_20.bvh", "bvh/02_01.bvh"}) {
        KEYPOSE_REQUIRE_MOCAP(file, path);
        const Clip fast = loadClip(path.string());
        Clip slow = fast;
        const int n = (fast.motion.frameCount() + 3) / 4;
        slow.motion.values.resize(n, fast.motion.values.cols());
        for (int i = 0; i < n; ++i)
            slow.motion.values.row(i) = fast.motion.values.row(4 * i);
        slow.motion.frameTime = 4 * fast.motion.frameTime;
        const Analysis a = analyze(fast);
        const Analysis b = analyze(slow);
        EXPECT_GE(a.leadIn, 1) << file;
        EXPECT_GE(b.leadIn, 1) << file;
        EXPECT_LE(std::abs(a.leadIn * fast.motion.frameTime - b.leadIn * slow.motion.frameTime),
                  slow.motion.frameTime + 1e-9)
            << file << ": " << a.leadIn << " frames at 120 fps, " << b.leadIn << " at 30";
    }
}

TEST(Refusals, NonFiniteValuesAreRefusedNamingTheFrame)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    for (float bad : {std::nanf(""), INFINITY, -INFINITY}) {
        Clip clip = loadClip(path.string());
        clip.motion.values(42, 5) = bad;
        try {
            analyze(clip);
            FAIL() << "accepted " << bad;
        } catch (const AnalysisError& e) {
            EXPECT_NE(std::string(e.what()).find("frame 42, channel 5"), std::string::npos)
                << e.what();
        }
    }
}

TEST(Refusals, FrameTimeOutsideTheRange)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const std::string text = test::readFile(path);
    const auto at = text.find("Frame Time:");
    ASSERT_NE(at, std::string::npos);
    const auto eol = text.find('\n', at);
    for (const char* ft : {"0.00001", "20", "0.0"}) {
        const auto file = std::filesystem::temp_directory_path()
                          / ("keypose_ft_" + std::to_string(::getpid()) + ".bvh");
        std::ofstream(file) << text.substr(0, at) << "Frame Time: " << ft << text.substr(eol);
        EXPECT_THROW(loadClip(file.string()), ParseError) << ft;
        std::filesystem::remove(file);
    }
    Clip clip = loadClip(path.string());
    clip.motion.frameTime = 1e-5;  // a clip built in code
    EXPECT_THROW(analyze(clip), AnalysisError);
    Params p;
    EXPECT_THROW(p.set("fps", "20000"), AnalysisError);
    EXPECT_NO_THROW(p.set("fps", "10000"));
}

// At the fastest frame rate allowed, a 312-frame clip needs factors of ~312 rows, not the
// 2¹⁸ rows (8 MB) a slowly converging λ used to store per factor (1.2 GB for the bank).
TEST(Memory, FactorsAreBoundedByTheSeriesLength)
{
    const double lam = hpLambda(0.1, 1e-4);
    const HpFactor f(lam, 312);
    EXPECT_LE(f.storedRows(), 312);
    EXPECT_TRUE(f.serves(312));
    EXPECT_FALSE(f.serves(100000));
    std::vector<double> y(400, 1.0);
    EXPECT_THROW(f.solve(y), AnalysisError);

    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    Params fast;
    fast.set("fps", "10000");
    const Analysis a = analyze(loadClip(path.string()), fast);
    EXPECT_EQ(a.scales.size(), 72u);
    for (const ScaleLevel& level : a.scales)
        EXPECT_TRUE(hpFactor(hpLambda(level.hz / 2, 1e-4), a.speed.size())->storedRows()
                    <= a.speed.size());
    EXPECT_LE(hpFactorCacheBytes(), kHpCacheBudget);
}

TEST(Memory, TheFactorCacheStaysWithinItsBudget)
{
    // Twenty slowly converging factors of 2¹⁸ rows (8 MB each) would be 160 MB.
    std::shared_ptr<const HpFactor> held = hpFactor(1e15);
    for (int i = 1; i < 20; ++i) {
        hpFactor(1e15 * (1.0 + i * 1e-3));
        EXPECT_LE(hpFactorCacheBytes(), kHpCacheBudget) << i;
    }
    std::vector<double> y(1000, 0.0);
    y[500] = 1.0;
    held->solve(y);  // evicted or not, a held factor stays usable
    EXPECT_TRUE(std::isfinite(y[0]));
}

TEST(Control, CancelThrowsAndProgressIsMonotoneToOne)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.string());
    std::vector<double> seen;
    AnalyzeControl control;
    control.progress = [&](double f, const char*) { seen.push_back(f); };
    analyze(clip, {}, control);
    ASSERT_GE(seen.size(), 5u);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_EQ(seen.front(), 0.0);
    EXPECT_EQ(seen.back(), 1.0);

    std::atomic<bool> cancel{true};
    AnalyzeControl stop;
    stop.cancel = &cancel;
    EXPECT_THROW(analyze(clip, {}, stop), AnalysisCancelled);
    // Set while the filter bank runs: stops at the next block.
    std::atomic<bool> later{false};
    AnalyzeControl mid;
    mid.cancel = &later;
    std::string lastStep;
    mid.progress = [&](double f, const char* step) {
        lastStep = step;
        if (f > 0.3)
            later = true;
    };
    EXPECT_THROW(analyze(clip, {}, mid), AnalysisCancelled);
    EXPECT_EQ(lastStep, "filter bank");
}

}  // namespace
}  // namespace keypose
