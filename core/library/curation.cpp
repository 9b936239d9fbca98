#include "core/library/curation.h"

#include "core/library/library.h"

#include <algorithm>
#include <cctype>

namespace keypose::library {

const std::vector<std::string>& labelNames()
{
    static const std::vector<std::string> names
        = { "none", "red", "yellow", "green", "blue", "purple" };
    return names;
}

std::string labelName(ColourLabel label)
{
    return labelNames().at(static_cast<size_t>(label));
}

std::optional<ColourLabel> parseLabel(const std::string& name)
{
    const auto& names = labelNames();
    for (size_t i = 0; i < names.size(); ++i)
        if (sameTag(name, names[i]))
            return static_cast<ColourLabel>(i);
    return std::nullopt;
}

namespace {
// At most 40 bytes of the user's text in a message, control bytes as '?'.
std::string excerpt(const std::string& text)
{
    std::string out = text.substr(0, 40);
    for (char& c : out)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
            c = '?';
    return out;
}
} // namespace

std::string normaliseTag(const std::string& text)
{
    const auto blank = [](unsigned char c) { return c == ' ' || c == '\t'; };
    size_t first = 0, last = text.size();
    while (first < last && blank(text[first]))
        ++first;
    while (last > first && blank(text[last - 1]))
        --last;
    const std::string tag = text.substr(first, last - first);
    const std::string quoted = "tag '" + excerpt(tag) + "'";
    if (tag.empty())
        throw LibraryError("tag '" + excerpt(text) + "': error: a tag cannot be empty");
    for (unsigned char c : tag) {
        if (c == ',')
            throw LibraryError(
                quoted + ": error: a tag cannot hold a comma (commas separate tags)");
        if (c == '\n' || c == '\r')
            throw LibraryError(quoted + ": error: a tag cannot hold a line break");
        if (c < 0x20 || c == 0x7f)
            throw LibraryError(quoted + ": error: a tag cannot hold a control character");
    }
    return tag;
}

bool sameTag(const std::string& a, const std::string& b)
{
    return a.size() == b.size()
        && std::equal(a.begin(), a.end(), b.begin(),
            [](unsigned char x, unsigned char y) { return std::tolower(x) == std::tolower(y); });
}

} // namespace keypose::library
