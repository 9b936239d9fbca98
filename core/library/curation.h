// Curating a library clip the digiKam / darktable way (issue 17): a rating of 0–5 stars, one
// colour label (darktable's five) and free tags. Plain values and their text forms; the library
// stores them in library.db (Library::setRating / setLabel / addTag / removeTag).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace keypose::library {

enum class ColourLabel { None, Red, Yellow, Green, Blue, Purple };

constexpr int kMaxRating = 5;

// "none", "red", "yellow", "green", "blue", "purple" (as stored in library.db).
std::string labelName(ColourLabel label);
// The label of a name above (ASCII case-insensitive); nullopt for any other text.
std::optional<ColourLabel> parseLabel(const std::string& name);
// Every label name, in order ("none" first): for messages and menus.
const std::vector<std::string>& labelNames();

// A tag as stored: `text` with spaces and tabs trimmed at both ends, case kept. Throws
// LibraryError "tag '…': error: …" for an empty tag or one holding a comma, a newline (or any
// control character): commas separate tags in lists and the text list output.
std::string normaliseTag(const std::string& text);
// Tags compare without regard to ASCII case ("Walk" and "walk" are one tag), as SQLite's NOCASE.
bool sameTag(const std::string& a, const std::string& b);

struct Curation {
    int rating = 0; // 0–5
    ColourLabel label = ColourLabel::None;
    std::vector<std::string> tags; // as first added, sorted case-insensitively

    bool operator==(const Curation&) const = default;
};

} // namespace keypose::library
