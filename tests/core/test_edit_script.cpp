// Edit scripts (core/keypose/edit_script.h): hand-worked lines, quoting, and every error's
// location and wording.
#include "core/keypose/edit_script.h"
#include "core/model/error.h"

#include <gtest/gtest.h>

namespace keypose {
namespace {

using Op = EditCommand::Op;

EditCommand one(std::string_view line)
{
    auto c = parseEditScriptLine(line, "s.txt", 1);
    EXPECT_TRUE(c.has_value()) << line;
    return c.value_or(EditCommand {});
}

// The whole what() of the ParseError the line gives ("" when it parses).
std::string errorOf(std::string_view line, int lineNumber = 1)
{
    try {
        parseEditScriptLine(line, "s.txt", lineNumber);
    } catch (const ParseError& e) {
        return e.what();
    }
    return "";
}

TEST(EditScript, BareNamesAndTheThreeActions)
{
    EXPECT_EQ(one("walk.bvh +12"), (EditCommand { "walk.bvh", Op::Add, 12, 1 }));
    EXPECT_EQ(one("sub/02_01.bvh -7"), (EditCommand { "sub/02_01.bvh", Op::Remove, 7, 1 }));
    EXPECT_EQ(one("walk.bvh reset"), (EditCommand { "walk.bvh", Op::Reset, 0, 1 }));
    EXPECT_EQ(one("\t walk.bvh \t +0012 \t"), (EditCommand { "walk.bvh", Op::Add, 12, 1 }));
    EXPECT_EQ(one("x +0").frame, 0);
    EXPECT_EQ(one("x -2147483647").frame, 2147483647);
    // Only a token's first '#' starts a comment; "reset" is a name where a name is expected.
    EXPECT_EQ(one("a#b.bvh +1").clip, "a#b.bvh");
    EXPECT_EQ(one("reset reset").clip, "reset");
    EXPECT_EQ(one("x.bvh +5 # a comment \"with quotes").frame, 5);
    EXPECT_EQ(one("x.bvh +5\r"), (EditCommand { "x.bvh", Op::Add, 5, 1 }));
}

TEST(EditScript, QuotedNamesWithSpacesAndEscapes)
{
    EXPECT_EQ(one("\"walk 01.bvh\" +12"), (EditCommand { "walk 01.bvh", Op::Add, 12, 1 }));
    EXPECT_EQ(one(R"("a \"q\" \\ b.bvh" reset)").clip, R"(a "q" \ b.bvh)");
    EXPECT_EQ(one("\"#x\" -3").clip, "#x");
    EXPECT_EQ(one("\"  \t\" -3").clip, "  \t");
}

TEST(EditScript, BlankAndCommentLinesDoNothing)
{
    for (std::string_view line : { "", "   ", "\t", "\r", "# x +1", "   # reset", "#" })
        EXPECT_FALSE(parseEditScriptLine(line, "s.txt", 1).has_value()) << line;
}

TEST(EditScript, ErrorsSayWhereAndWhatWasExpected)
{
    EXPECT_EQ(errorOf("x.bvh +2147483648", 3),
        "s.txt:3:8: error: expected a frame number, got '2147483648' "
        "(frame number out of range (0–2147483647))");
    EXPECT_EQ(errorOf("x.bvh -99999999999999999999999"),
        "s.txt:1:8: error: expected a frame number, got '9999999999999999…' "
        "(frame number out of range (0–2147483647))");
    EXPECT_EQ(errorOf("x.bvh +12 extra"),
        "s.txt:1:11: error: expected the end of the line or a '#' comment after the edit, "
        "got 'extra'");
    EXPECT_EQ(errorOf("\"walk 01.bvh +12"),
        "s.txt:1:17: error: expected '\"' closing the clip name opened at column 1, "
        "got end of line");
    EXPECT_EQ(
        errorOf("x.bvh +"), "s.txt:1:8: error: expected a frame number after '+', got end of line");
    EXPECT_EQ(errorOf("x.bvh -a"), "s.txt:1:8: error: expected a frame number after '-', got 'a'");
    EXPECT_EQ(errorOf("x.bvh 12"),
        "s.txt:1:7: error: expected '+FRAME', '-FRAME' or 'reset' after the clip name, got '12'");
    EXPECT_EQ(errorOf("x.bvh   # no action"),
        "s.txt:1:9: error: expected '+FRAME', '-FRAME' or 'reset' after the clip name, "
        "got '#'");
    EXPECT_EQ(errorOf("x.bvh"),
        "s.txt:1:6: error: expected '+FRAME', '-FRAME' or 'reset' after the clip name, "
        "got end of line");
    EXPECT_EQ(errorOf("x.bvh +12x"),
        "s.txt:1:7: error: expected '+FRAME', '-FRAME' or 'reset' followed by a space or the "
        "end of line, got '+12x'");
    EXPECT_EQ(errorOf("x.bvh +1#c"),
        "s.txt:1:7: error: expected '+FRAME', '-FRAME' or 'reset' followed by a space or the "
        "end of line, got '+1#c'");
    EXPECT_EQ(errorOf("x.bvh resets"),
        "s.txt:1:7: error: expected '+FRAME', '-FRAME' or 'reset' followed by a space or the "
        "end of line, got 'resets'");
    EXPECT_EQ(errorOf(R"("a\q" +1)"),
        "s.txt:1:4: error: expected '\"' or '\\' after '\\' in a quoted clip name, got 'q\"'");
    EXPECT_EQ(errorOf("\"a\\"),
        "s.txt:1:4: error: expected '\"' or '\\' after '\\' in a quoted clip name, "
        "got end of line");
    EXPECT_EQ(errorOf("ab\"c +1"),
        "s.txt:1:3: error: expected a space after the clip name (quote a name that holds "
        "'\"'), got '\"c'");
    EXPECT_EQ(errorOf("\"x\"+1"),
        "s.txt:1:4: error: expected a space after the quoted clip name, got '+1'");
    EXPECT_EQ(errorOf("\"\" +1"), "s.txt:1:1: error: expected a clip name, got '\"\"'");
}

TEST(EditScript, ExcerptsAreShortAndEscaped)
{
    // Control bytes, bytes ≥ 0x80, ' and \ are escaped; at most 16 bytes are shown.
    EXPECT_EQ(errorOf("x.bvh +1 \x01\xff'\\"),
        "s.txt:1:10: error: expected the end of the line or a '#' comment after the edit, "
        "got '\\x01\\xff\\'\\\\'");
    EXPECT_EQ(errorOf("x.bvh +1 abcdefghijklmnopqrstuvwxyz"),
        "s.txt:1:10: error: expected the end of the line or a '#' comment after the edit, "
        "got 'abcdefghijklmnop…'");
}

TEST(EditScript, WholeScriptsNumberLinesFromOne)
{
    const auto cmds = parseEditScript("a +1\n\n# note\nb -2\r\n\"c d\" reset", "s.txt");
    ASSERT_EQ(cmds.size(), 3u);
    EXPECT_EQ(cmds[0], (EditCommand { "a", Op::Add, 1, 1 }));
    EXPECT_EQ(cmds[1], (EditCommand { "b", Op::Remove, 2, 4 }));
    EXPECT_EQ(cmds[2], (EditCommand { "c d", Op::Reset, 0, 5 }));
    EXPECT_TRUE(parseEditScript("", "s.txt").empty());
    EXPECT_TRUE(parseEditScript("\n\n", "s.txt").empty());
    try {
        parseEditScript("a +1\nb +x\nc +2\n", "s.txt");
        ADD_FAILURE() << "no error";
    } catch (const ParseError& e) {
        EXPECT_EQ(e.line(), 2);
        EXPECT_EQ(e.column(), 4);
    }
}

} // namespace
} // namespace keypose
