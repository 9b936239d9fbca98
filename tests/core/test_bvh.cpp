// BVH reader: every real clip loads with the counts SOURCES.md gives; hand-made edge cases
// (line endings, BOM, tabs, exponents, odd channel orders, deep nesting); streaming equals
// in-memory parsing, including tokens split across chunk boundaries.
#include "core/formats/bvh.h"
#include "core/formats/clip_loader.h"
#include "core/formats/text_reader.h"
#include "tests/core/test_support.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace keypose {
namespace {

using test::readFile;

std::filesystem::path fixture(const std::string& name)
{
    return test::testDataDir() / "bvh" / name;
}

struct Layout {
    int joints; // incl. End Sites
    int endSites;
    int channels;
};

// From SOURCES.md: CMU-Daz 43 joints + 14 End Sites, 132 channels; CMU-MB / 3dsMax 31 + 7, 96;
// Bandai Namco 22 + 5, 6 channels on every joint = 132.
const std::map<std::string, Layout> kLayouts = {
    { "CMU-Daz", { 57, 14, 132 } },
    { "CMU-MB", { 38, 7, 96 } },
    { "CMU-3dsMax", { 38, 7, 96 } },
    { "BandaiNamco", { 27, 5, 132 } },
};

struct RealClip {
    std::string file;
    int frames;
    std::string layout;
    double fps;
};

// Frame counts as listed in SOURCES.md.
const std::vector<RealClip> kClips = {
    { "bvh/07_01.bvh", 317, "CMU-Daz", 120 },
    { "bvh/07_02.bvh", 330, "CMU-Daz", 120 },
    { "bvh/07_03.bvh", 416, "CMU-Daz", 120 },
    { "bvh/07_06.bvh", 418, "CMU-Daz", 120 },
    { "bvh/08_01.bvh", 278, "CMU-Daz", 120 },
    { "bvh/08_02.bvh", 310, "CMU-Daz", 120 },
    { "bvh/02_01.bvh", 344, "CMU-Daz", 120 },
    { "bvh/12_01.bvh", 524, "CMU-Daz", 120 },
    { "bvh/03_01.bvh", 433, "CMU-Daz", 120 },
    { "bvh/09_01.bvh", 149, "CMU-Daz", 120 },
    { "bvh/09_02.bvh", 131, "CMU-Daz", 120 },
    { "bvh/02_03.bvh", 174, "CMU-Daz", 120 },
    { "bvh/13_11.bvh", 416, "CMU-Daz", 120 },
    { "bvh/02_04.bvh", 484, "CMU-Daz", 120 },
    { "bvh/13_10.bvh", 2397, "CMU-Daz", 120 },
    { "bvh/131_01.bvh", 994, "CMU-3dsMax", 120 },
    { "bvh/131_03.bvh", 1102, "CMU-3dsMax", 120 },
    { "bvh/05_20.bvh", 1096, "CMU-MB", 120 },
    { "bvh/94_01.bvh", 3602, "CMU-3dsMax", 120 },
    { "bvh-other/bandainamco_dataset-1_walk_normal_001.bvh", 195, "BandaiNamco", 30 },
    { "bvh-other/bandainamco_dataset-1_dance-short_normal_001.bvh", 1901, "BandaiNamco", 30 },
    { "bvh-other/bandainamco_dataset-1_punch_normal_001.bvh", 224, "BandaiNamco", 30 },
    { "bvh-other/bandainamco_dataset-2_raise-up-both-hands_normal_001.bvh", 51, "BandaiNamco", 30 },
};

TEST(Bvh, EveryRealClipLoadsWithItsFrameAndChannelCounts)
{
    int bvhFiles = 0;
    for (const char* sub : { "bvh", "bvh-other" }) {
        KEYPOSE_REQUIRE_MOCAP(sub, dir);
        for (const auto& e : std::filesystem::directory_iterator(dir))
            bvhFiles += e.path().extension() == ".bvh";
    }
    EXPECT_EQ(bvhFiles, static_cast<int>(kClips.size())) << "a clip is not listed in kClips";
    for (const RealClip& rc : kClips) {
        SCOPED_TRACE(rc.file);
        KEYPOSE_REQUIRE_MOCAP(rc.file, path);
        const Clip clip = loadBvh(path.string());
        const Layout& l = kLayouts.at(rc.layout);
        EXPECT_EQ(clip.motion.frameCount(), rc.frames);
        EXPECT_EQ(clip.skeleton.jointCount(), l.joints);
        EXPECT_EQ(std::count(clip.skeleton.endSite.begin(), clip.skeleton.endSite.end(), true),
            l.endSites);
        EXPECT_EQ(clip.skeleton.channelCount(), l.channels);
        EXPECT_EQ(clip.motion.values.cols(), l.channels);
        EXPECT_NEAR(clip.motion.fps(), rc.fps, 0.01);
        EXPECT_TRUE(clip.warnings.empty()) << clip.warnings.front().message;
        EXPECT_EQ(clip.format, ClipFormat::Bvh);
        EXPECT_EQ(clip.path, path.string());
        for (int j = 0; j < clip.skeleton.jointCount(); ++j)
            EXPECT_LT(clip.skeleton.parents[j], j);
        EXPECT_TRUE(clip.motion.values.allFinite());
    }
}

TEST(Bvh, RealClipsHaveTheirLayoutsChannelOrders)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", daz);
    const Clip c = loadBvh(daz.string());
    EXPECT_EQ(c.skeleton.names[0], "hip");
    const std::vector<Channel> root = { Channel::Xposition, Channel::Yposition, Channel::Zposition,
        Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };
    EXPECT_EQ(c.skeleton.channels[0], root);
    const int lShin = c.skeleton.find("lShin");
    ASSERT_GE(lShin, 0);
    const std::vector<Channel> zxy = { Channel::Zrotation, Channel::Xrotation, Channel::Yrotation };
    EXPECT_EQ(c.skeleton.channels[lShin], zxy);
    EXPECT_GE(c.skeleton.find("lFoot_End"), 0);
    // Units guess: Daz figures are ~150 units tall -> centimetres.
    EXPECT_DOUBLE_EQ(c.lengthUnitToMetres, 0.01);

    KEYPOSE_REQUIRE_MOCAP("bvh/131_01.bvh", max);
    const Clip m = loadBvh(max.string());
    int zyx = 0, zxyCount = 0;
    for (const auto& ch : m.skeleton.channels) {
        zyx += ch
            == std::vector<Channel> { Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };
        zxyCount += ch == zxy;
    }
    // SOURCES.md: 3dsMax layout mixes 18 ZYX joints and 12 ZXY joints (+ the root).
    EXPECT_EQ(zyx, 18);
    EXPECT_EQ(zxyCount, 12);
    EXPECT_NEAR(m.lengthUnitToMetres, 0.0254 / 0.45, 1e-12);

    KEYPOSE_REQUIRE_MOCAP("bvh-other/bandainamco_dataset-1_walk_normal_001.bvh", bandai);
    const Clip b = loadBvh(bandai.string());
    EXPECT_DOUBLE_EQ(b.lengthUnitToMetres, 0.01);  // cm-scale, ~184 units across at rest
    for (const auto& ch : b.skeleton.channels) {
        if (!ch.empty()) {
            EXPECT_EQ(ch.size(), 6u);
        }
    }
}

TEST(Bvh, FirstValuesOfARealClipAreReadExactly)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", daz);
    const std::string text = readFile(daz);
    // The first motion row, read independently of the parser: the line after "Frame Time:".
    const auto ft = text.find("Frame Time:");
    ASSERT_NE(ft, std::string::npos);
    const auto rowStart = text.find('\n', ft) + 1;
    std::istringstream row(text.substr(rowStart, text.find('\n', rowStart) - rowStart));
    row.imbue(std::locale::classic());
    std::vector<double> expected;
    for (double v; row >> v;)
        expected.push_back(v);
    const Clip c = parseBvh(text, "07_01.bvh");
    ASSERT_EQ(static_cast<int>(expected.size()), c.skeleton.channelCount());
    for (std::size_t k = 0; k < expected.size(); ++k)
        EXPECT_EQ(
            c.motion.values(0, static_cast<Eigen::Index>(k)), static_cast<float>(expected[k]));
}

// Tokens and their total bytes as the reader sees them, and (independently) as an istream does.
std::pair<std::size_t, std::size_t> countTokens(detail::TextReader& in)
{
    std::size_t tokens = 0, bytes = 0;
    for (;;) {
        in.skipWhitespace();
        const std::string_view t = in.token();
        if (t.empty())
            break;
        ++tokens;
        bytes += t.size();
    }
    return { tokens, bytes };
}

std::pair<std::size_t, std::size_t> countTokens(const std::string& text)
{
    std::size_t tokens = 0, bytes = 0;
    std::istringstream ss(text);
    for (std::string t; ss >> t;) {
        ++tokens;
        bytes += t.size();
    }
    return { tokens, bytes };
}

TEST(Bvh, StreamingEqualsInMemoryAcrossChunkBoundaries)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", path);
    const std::string text = readFile(path);
    const Clip inMemory = parseBvh(text, "05_20.bvh");
    const Clip streamed = loadBvh(path.string());
    EXPECT_EQ(inMemory.motion.values, streamed.motion.values);
    EXPECT_EQ(inMemory.skeleton.names, streamed.skeleton.names);
    // Small chunks put chunk boundaries inside numbers, keywords and CRLFs.
    for (const std::size_t chunk : { std::size_t(16384), std::size_t(16411), std::size_t(20000) }) {
        std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(
            std::fopen(path.c_str(), "rb"), &std::fclose);
        ASSERT_TRUE(f);
        detail::TextReader in(f.get(), static_cast<std::int64_t>(text.size()), "05_20.bvh", chunk);
        const auto [tokens, bytes] = countTokens(in);
        const auto [expectTokens, expectBytes] = countTokens(text);
        EXPECT_EQ(tokens, expectTokens) << chunk;
        EXPECT_EQ(bytes, expectBytes) << chunk;
    }
}

TEST(Bvh, StreamingReadsPastAStaleSmallerFileSize)
{
    // The reader's buffer is sized from the size it is given: a file that grew since (the size
    // is stale) must still be read to its end, in more refills.
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", path);
    const std::string text = readFile(path);
    const auto [expectTokens, expectBytes] = countTokens(text);
    for (const std::int64_t stated : { std::int64_t(0), std::int64_t(100), std::int64_t(70000) }) {
        std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(
            std::fopen(path.c_str(), "rb"), &std::fclose);
        ASSERT_TRUE(f);
        detail::TextReader in(f.get(), stated, "05_20.bvh");
        const auto [tokens, bytes] = countTokens(in);
        EXPECT_EQ(tokens, expectTokens) << stated;
        EXPECT_EQ(bytes, expectBytes) << stated;
        EXPECT_EQ(in.offset(), static_cast<std::int64_t>(text.size())) << stated;
    }
}

TEST(Bvh, LineEndingsBomTabsAndCaseGiveTheSameClip)
{
    const Clip ref = loadBvh(fixture("tabs_lf.bvh").string());
    ASSERT_EQ(ref.motion.frameCount(), 3);
    EXPECT_EQ(ref.skeleton.names, (std::vector<std::string> { "Hips", "Chest", "Chest_End" }));
    EXPECT_FLOAT_EQ(ref.motion.values(2, 0), 2.0f); // "2e0"
    EXPECT_FLOAT_EQ(ref.motion.values(2, 1), 2.5f); // "2.5E+0"
    EXPECT_FLOAT_EQ(ref.motion.values(1, 3), 90.0f);
    EXPECT_NEAR(ref.motion.frameTime, 0.0333333, 1e-12);
    for (const char* name : { "crlf.bvh", "cr_only.bvh", "bom.bvh", "mixed_case_keywords.bvh" }) {
        SCOPED_TRACE(name);
        const Clip c = loadBvh(fixture(name).string());
        EXPECT_EQ(c.skeleton.names, ref.skeleton.names);
        EXPECT_EQ(c.skeleton.offsets, ref.skeleton.offsets);
        EXPECT_EQ(c.motion.values, ref.motion.values);
        EXPECT_TRUE(c.warnings.empty());
    }
}

TEST(Bvh, LineNumbersCountCrLfAndLoneCrAsOneLine)
{
    for (const char* name : { "tabs_lf.bvh", "crlf.bvh", "cr_only.bvh" }) {
        std::string text = readFile(fixture(name));
        const auto pos = text.find("2e0"); // on line 21
        text.replace(pos, 3, "2x0");
        try {
            parseBvh(text, name);
            ADD_FAILURE() << name << " parsed";
        } catch (const ParseError& e) {
            EXPECT_EQ(e.line(), 21) << e.what();
            EXPECT_EQ(e.column(), 1) << e.what();
        }
    }
}

TEST(Bvh, OddChannelOrdersZeroChannelJointsAndEndSites)
{
    const Clip c = loadBvh(fixture("odd_channels.bvh").string());
    const Skeleton& s = c.skeleton;
    ASSERT_EQ(s.names,
        (std::vector<std::string> {
            "root", "fixed", "a", "b", "c", "c_End", "nochannels", "nochannels_End" }));
    EXPECT_EQ(s.parents, (std::vector<int> { -1, 0, 1, 2, 3, 4, 0, 6 }));
    EXPECT_EQ(s.channels[0],
        (std::vector<Channel> { Channel::Zposition, Channel::Yrotation, Channel::Xposition,
            Channel::Xrotation, Channel::Yposition, Channel::Zrotation }));
    EXPECT_TRUE(s.channels[1].empty());
    EXPECT_TRUE(s.channels[6].empty());
    EXPECT_EQ(s.firstChannel, (std::vector<int> { 0, 6, 6, 9, 11, 12, 12, 12 }));
    EXPECT_TRUE(s.endSite[5]);
    EXPECT_TRUE(s.endSite[7]);
    EXPECT_FALSE(s.endSite[6]);
    EXPECT_EQ(s.offsets[7], Eigen::Vector3d(-1, 0, 0));
    EXPECT_EQ(c.motion.values.cols(), 12);
    EXPECT_FLOAT_EQ(c.motion.values(1, 11), 6.0f);
    EXPECT_FLOAT_EQ(c.motion.values(1, 0), -3.0f);
}

TEST(Bvh, NestingUpToTheLimitLoadsAndOneDeeperFails)
{
    const Clip c = loadBvh(fixture("deep_256.bvh").string());
    EXPECT_EQ(c.skeleton.jointCount(), 256);
    EXPECT_EQ(c.skeleton.parents.back(), 254);
    ParseLimits tight;
    tight.maxDepth = 255;
    EXPECT_THROW(loadBvh(fixture("deep_256.bvh").string(), tight), ParseError);
}

TEST(Bvh, LimitsAreCheckedBeforeAllocating)
{
    ParseLimits limits;
    limits.maxJoints = 2;
    try {
        loadBvh(fixture("tabs_lf.bvh").string(), limits);
        ADD_FAILURE();
    } catch (const ParseError& e) {
        EXPECT_NE(e.message().find("maxJoints"), std::string::npos) << e.what();
        EXPECT_EQ(e.line(), 10);
    }
    limits = {};
    limits.maxChannels = 8;
    EXPECT_THROW(loadBvh(fixture("tabs_lf.bvh").string(), limits), ParseError);
    limits = {};
    limits.maxValues = 26; // 3 frames x 9 channels = 27
    EXPECT_THROW(loadBvh(fixture("tabs_lf.bvh").string(), limits), ParseError);
    limits.maxValues = 27;
    EXPECT_EQ(loadBvh(fixture("tabs_lf.bvh").string(), limits).motion.frameCount(), 3);
}

TEST(Bvh, FewerRowsThanDeclaredIsAWarningNamingBothCounts)
{
    std::string text = readFile(fixture("tabs_lf.bvh"));
    text.replace(text.find("Frames: 3"), 9, "Frames: 7");
    const Clip c = parseBvh(text, "short.bvh");
    EXPECT_EQ(c.motion.frameCount(), 3);
    ASSERT_EQ(c.warnings.size(), 1u);
    EXPECT_EQ(c.warnings[0].code, "frames-short");
    EXPECT_NE(c.warnings[0].message.find("7"), std::string::npos);
    EXPECT_NE(c.warnings[0].message.find("3"), std::string::npos);
    EXPECT_EQ(c.warnings[0].line, 17);
}

TEST(Bvh, MissingFileIsAParseErrorNamingIt)
{
    try {
        loadClip("/nonexistent/x.bvh");
        ADD_FAILURE();
    } catch (const ParseError& e) {
        EXPECT_EQ(e.file(), "/nonexistent/x.bvh");
    }
    EXPECT_THROW(loadClip(fixture("tabs_lf.bvh").string() + ".txt"), ParseError);
}

TEST(Bvh, LoadClipOverridesTheFrameRate)
{
    LoadOptions o;
    o.fps = 60.0;
    EXPECT_DOUBLE_EQ(loadClip(fixture("tabs_lf.bvh").string(), o).motion.frameTime, 1.0 / 60.0);
    o.fps = -1.0;
    EXPECT_THROW(loadClip(fixture("tabs_lf.bvh").string(), o), ParseError);
}

} // namespace
} // namespace keypose
