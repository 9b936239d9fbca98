#include "core/keypose/edit_script.h"

#include "core/model/error.h"

#include <climits>
#include <cstdio>

namespace keypose {
namespace {

bool isSpace(char c)
{
    return c == ' ' || c == '\t';
}

// What was found at `pos`, for "got '…'": the rest of the token, at most 16 bytes, with bytes
// that are not printable ASCII (and ' and \) escaped, so an error never carries raw file bytes.
std::string got(std::string_view line, size_t pos)
{
    if (pos >= line.size())
        return "end of line";
    std::string out = "'";
    size_t i = pos;
    for (; i < line.size() && i < pos + 16 && (i == pos || !isSpace(line[i])); ++i) {
        const unsigned char c = static_cast<unsigned char>(line[i]);
        if (c == '\'' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else if (c >= 0x20 && c < 0x7f) {
            out += static_cast<char>(c);
        } else {
            char buf[5];
            std::snprintf(buf, sizeof buf, "\\x%02x", c);
            out += buf;
        }
    }
    if (i < line.size() && !isSpace(line[i]))
        out += "…";
    return out + "'";
}

struct LineParser {
    std::string_view line;
    const std::string& name;
    int lineNumber;
    size_t pos = 0;

    [[noreturn]] void fail(
        size_t at, const std::string& expected, const std::string& why = {}) const
    {
        throw ParseError(name, lineNumber, static_cast<int>(at) + 1,
            "expected " + expected + ", got " + got(line, at) + why);
    }
    void skipSpace()
    {
        while (pos < line.size() && isSpace(line[pos]))
            ++pos;
    }
    bool atEndOrComment() const { return pos == line.size() || line[pos] == '#'; }

    std::string clip()
    {
        std::string out;
        if (line[pos] != '"') {
            while (pos < line.size() && !isSpace(line[pos])) {
                if (line[pos] == '"')
                    fail(pos, "a space after the clip name (quote a name that holds '\"')");
                out += line[pos++];
            }
            return out;
        }
        const size_t open = pos++;
        for (;;) {
            if (pos == line.size())
                fail(
                    pos, "'\"' closing the clip name opened at column " + std::to_string(open + 1));
            const char c = line[pos];
            if (c == '"')
                break;
            if (c == '\\') {
                if (pos + 1 == line.size() || (line[pos + 1] != '"' && line[pos + 1] != '\\'))
                    fail(pos + 1, "'\"' or '\\' after '\\' in a quoted clip name");
                ++pos;
            }
            out += line[pos++];
        }
        ++pos; // the closing quote
        if (out.empty())
            fail(open, "a clip name");
        if (pos < line.size() && !isSpace(line[pos]))
            fail(pos, "a space after the quoted clip name");
        return out;
    }

    // Digits after '+' or '-': 0–INT_MAX, read without std::stoi so nothing is out of range.
    int frame()
    {
        const size_t start = pos;
        long long value = 0;
        while (pos < line.size() && line[pos] >= '0' && line[pos] <= '9') {
            value = value * 10 + (line[pos++] - '0');
            if (value > INT_MAX) {
                pos = start;
                fail(start, "a frame number", " (frame number out of range (0–2147483647))");
            }
        }
        if (pos == start)
            fail(start, std::string("a frame number after '") + line[start - 1] + "'");
        return static_cast<int>(value);
    }

    std::optional<EditCommand> parse()
    {
        if (!line.empty() && line.back() == '\r')
            line.remove_suffix(1);
        skipSpace();
        if (atEndOrComment())
            return std::nullopt;
        EditCommand c;
        c.line = lineNumber;
        c.clip = clip();
        skipSpace();
        const size_t actionAt = pos;
        if (pos < line.size() && (line[pos] == '+' || line[pos] == '-')) {
            c.op = line[pos++] == '+' ? EditCommand::Op::Add : EditCommand::Op::Remove;
            c.frame = frame();
        } else if (line.substr(pos, 5) == "reset") {
            c.op = EditCommand::Op::Reset;
            pos += 5;
        } else {
            fail(pos, "'+FRAME', '-FRAME' or 'reset' after the clip name");
        }
        if (pos < line.size() && !isSpace(line[pos]))
            fail(actionAt, "'+FRAME', '-FRAME' or 'reset' followed by a space or the end of line");
        skipSpace();
        if (!atEndOrComment())
            fail(pos, "the end of the line or a '#' comment after the edit");
        return c;
    }
};

} // namespace

std::optional<EditCommand> parseEditScriptLine(
    std::string_view line, const std::string& name, int lineNumber)
{
    return LineParser { line, name, lineNumber }.parse();
}

std::vector<EditCommand> parseEditScript(std::string_view text, const std::string& name)
{
    std::vector<EditCommand> out;
    int lineNumber = 1;
    for (size_t start = 0; start <= text.size(); ++lineNumber) {
        size_t end = text.find('\n', start);
        if (end == std::string_view::npos)
            end = text.size();
        if (auto c = parseEditScriptLine(text.substr(start, end - start), name, lineNumber))
            out.push_back(std::move(*c));
        start = end + 1;
    }
    return out;
}

} // namespace keypose
