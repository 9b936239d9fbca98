// Paths and messages on a terminal line: one file name is one row whatever bytes it holds.
#pragma once

#include <cstdio>
#include <string>

namespace keypose::cli {

// Text for a terminal line: a path or message with backslash, newline, tab, CR and other control
// bytes written C-style (\\, \n, \t, \r, \x1b), so one name is one row (docs/library.md).
inline std::string escapeText(const std::string& text)
{
    std::string out;
    out.reserve(text.size());
    for (unsigned char c : text) {
        switch (c) {
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        case '\r':
            out += "\\r";
            break;
        default:
            if (c < 0x20 || c == 0x7f) {
                char buf[5];
                std::snprintf(buf, sizeof buf, "\\x%02x", c);
                out += buf;
            } else {
                out += static_cast<char>(c);
            }
        }
    }
    return out;
}

} // namespace keypose::cli
