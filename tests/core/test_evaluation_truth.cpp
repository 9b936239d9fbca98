// The ground-truth file (docs/formats.md, "Ground truth"): a hand-written file, round trip,
// and malformed files reported at file:line:column.
#include "core/evaluation/truth.h"
#include "core/model/error.h"
#include "test_support.h"

#include <filesystem>
#include <gtest/gtest.h>

namespace keypose {
namespace {

const char* kGood = R"({
 "format": "keypose-truth",
 "version": 1,
 "clip": "07_01.bvh",
 "category": "walk",
 "frames": [40, 95, 151],
 "span": [30, 160],
 "made_by": "a person",
 "method": "heel strikes, by eye"
})";

TEST(GroundTruthFile, ReadsAHandWrittenFile)
{
    const GroundTruth t = truthFromJsonText(kGood, "x.truth.json");
    EXPECT_EQ(t.clip, "07_01.bvh");
    EXPECT_EQ(t.category, "walk");
    EXPECT_EQ(t.frames, (std::vector<int> { 40, 95, 151 }));
    ASSERT_TRUE(t.span);
    EXPECT_EQ(t.span->first, 30);
    EXPECT_EQ(t.span->last, 160);
    EXPECT_FALSE(t.tolerance);
    EXPECT_EQ(t.madeBy, "a person");
    EXPECT_EQ(t.method, "heel strikes, by eye");
}

TEST(GroundTruthFile, RoundTripsThroughAFile)
{
    GroundTruth t;
    t.clip = "a.bvh";
    t.category = "punch";
    t.frames = { 3, 9, 27 };
    t.span = FrameSpan { 0, 40 };
    t.tolerance = 2.5;
    t.madeBy = "test";
    const auto path = std::filesystem::temp_directory_path() / "keypose_truth_roundtrip.truth.json";
    saveTruth(path.string(), t);
    const GroundTruth back = loadTruth(path.string());
    std::filesystem::remove(path);
    EXPECT_EQ(back.frames, t.frames);
    EXPECT_EQ(back.span->first, 0);
    EXPECT_EQ(back.span->last, 40);
    EXPECT_EQ(*back.tolerance, 2.5);
    EXPECT_EQ(back.category, "punch");
    EXPECT_EQ(back.method, "");
}

TEST(GroundTruthFile, PathIsBesideTheClipOrInTheFolder)
{
    EXPECT_EQ(truthPathFor("/m/bvh/07_01.bvh"), "/m/bvh/07_01.bvh.truth.json");
    EXPECT_EQ(truthPathFor("/m/bvh/07_01.bvh", "/t"), "/t/07_01.bvh.truth.json");
}

struct Bad {
    const char* what;
    std::string text;
    int line, column;
    const char* message; // a piece of the message
};

std::string replaced(std::string text, const std::string& from, const std::string& to)
{
    text.replace(text.find(from), from.size(), to);
    return text;
}

TEST(GroundTruthFile, MalformedFilesNameTheirLine)
{
    const std::string good = kGood;
    // Lines of kGood: 1 "{", 2 format, 3 version, 4 clip, 5 category, 6 frames, 7 span,
    // 8 made_by, 9 method, 10 "}". Columns count from 1; the value of "frames" is at column 12.
    const std::vector<Bad> cases = {
        // nlohmann reports a syntax error at the end of the token it did not expect.
        { "not JSON", replaced(good, "\"walk\",", "\"walk\""), 6, 9, "expected JSON" },
        { "wrong format", replaced(good, "keypose-truth", "keypose-edits"), 2, 12, "format" },
        { "newer version", replaced(good, "\"version\": 1", "\"version\": 2"), 3, 13, "version" },
        { "category not a string", replaced(good, "\"walk\"", "7"), 5, 14, "category" },
        { "frames not a list", replaced(good, "[40, 95, 151]", "40"), 6, 12, "list" },
        { "a negative frame", replaced(good, "95", "-95"), 6, 17, "frame number" },
        { "a fractional frame", replaced(good, "151", "151.5"), 6, 21, "frame number" },
        { "frames out of order", replaced(good, "[40, 95, 151]", "[40, 151, 95]"), 6, 22,
            "ascending" },
        { "span reversed", replaced(good, "[30, 160]", "[160, 30]"), 7, 10, "FIRST" },
        { "span misses a frame", replaced(good, "[30, 160]", "[50, 160]"), 7, 10, "every" },
        { "one frame, no tolerance", replaced(good, "[40, 95, 151]", "[40]"), 6, 12,
            "two or more" },
        { "zero tolerance", replaced(good, "\"span\"", "\"tolerance\": 0, \"span\""), 7, 15,
            "positive" },
        { "anonymous", replaced(good, "\"a person\"", "\"\""), 8, 13, "made_by" },
        { "no category", replaced(good, " \"category\": \"walk\",\n", ""), 1, 1,
            "missing \"category\"" },
    };
    for (const Bad& b : cases) {
        try {
            truthFromJsonText(b.text, "bad.truth.json");
            ADD_FAILURE() << b.what << ": accepted";
        } catch (const ParseError& e) {
            EXPECT_EQ(e.file(), "bad.truth.json") << b.what;
            EXPECT_EQ(e.line(), b.line) << b.what << ": " << e.what();
            EXPECT_EQ(e.column(), b.column) << b.what << ": " << e.what();
            EXPECT_NE(e.message().find(b.message), std::string::npos) << b.what << ": " << e.what();
        }
    }
}

TEST(GroundTruthFile, MissingFileIsAnError)
{
    EXPECT_THROW(loadTruth("/nonexistent/x.truth.json"), std::runtime_error);
}

} // namespace
} // namespace keypose
