#include "core/evaluation/truth.h"

#include "core/keypose/edits.h"
#include "core/formats/safe_open.h"
#include "core/model/error.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

namespace keypose {
namespace {

constexpr const char* kFormat = "keypose-truth";
constexpr int kVersion = 1;

// Positions in the text for errors: nlohmann 3.11 keeps none on values, so the few places a
// semantic error can point to are found again in the text (a flat object, keys at depth 1).
struct Locator {
    const std::string& text;
    const std::string& name;

    std::pair<int, int> lineColumn(size_t at) const
    {
        int line = 1, column = 1;
        for (size_t i = 0; i < std::min(at, text.size()); ++i) {
            if (text[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        return { line, column };
    }
    // Offset of the value of top-level key `key` (npos if absent).
    size_t valueOf(const std::string& key) const
    {
        int depth = 0;
        bool inString = false;
        size_t stringStart = 0;
        for (size_t i = 0; i < text.size(); ++i) {
            const char c = text[i];
            if (inString) {
                if (c == '\\')
                    ++i;
                else if (c == '"') {
                    inString = false;
                    if (depth == 1 && text.compare(stringStart + 1, i - stringStart - 1, key) == 0
                        && i - stringStart - 1 == key.size()) {
                        size_t j = text.find_first_not_of(" \t\r\n", i + 1);
                        if (j != std::string::npos && text[j] == ':')
                            return text.find_first_not_of(" \t\r\n", j + 1);
                    }
                }
            } else if (c == '"') {
                inString = true;
                stringStart = i;
            } else if (c == '{' || c == '[') {
                ++depth;
            } else if (c == '}' || c == ']') {
                --depth;
            }
        }
        return std::string::npos;
    }
    // Offset of element `index` of the array starting at `at`.
    size_t element(size_t at, size_t index) const
    {
        int depth = 0;
        bool inString = false;
        size_t seen = 0;
        for (size_t i = at; i < text.size(); ++i) {
            const char c = text[i];
            if (inString) {
                if (c == '\\')
                    ++i;
                else if (c == '"')
                    inString = false;
                continue;
            }
            if (c == '"')
                inString = true;
            if (c == '[' || c == '{') {
                if (++depth == 1)
                    continue;
            } else if (c == ']' || c == '}') {
                --depth;
            } else if (depth == 1 && c == ',') {
                ++seen;
                continue;
            }
            if (depth >= 1 && seen == index && !std::isspace(static_cast<unsigned char>(c)))
                return i;
        }
        return at;
    }
    [[noreturn]] void fail(size_t at, const std::string& message) const
    {
        const auto [line, column] = at == std::string::npos ? std::pair { 1, 1 } : lineColumn(at);
        throw ParseError(name, line, column, message);
    }
    [[noreturn]] void failKey(const std::string& key, const std::string& message) const
    {
        fail(valueOf(key), message);
    }
};

} // namespace

std::string truthPathFor(const std::string& clipPath, const std::string& dir)
{
    const std::filesystem::path clip(clipPath);
    const std::string file = clip.filename().string() + ".truth.json";
    return dir.empty() ? (clip.parent_path() / file).string()
                       : (std::filesystem::path(dir) / file).string();
}

std::string truthToJsonText(const GroundTruth& truth)
{
    nlohmann::ordered_json doc;
    doc["format"] = kFormat;
    doc["version"] = kVersion;
    doc["clip"] = truth.clip;
    doc["category"] = truth.category;
    doc["frames"] = "@frames@"; // written on one line below: short, diff-friendly
    if (truth.span)
        doc["span"] = { truth.span->first, truth.span->last };
    if (truth.tolerance)
        doc["tolerance"] = *truth.tolerance;
    doc["made_by"] = truth.madeBy;
    if (!truth.method.empty())
        doc["method"] = truth.method;
    std::string text = doc.dump(1);
    const std::string placeholder = "\"@frames@\"";
    text.replace(text.find(placeholder), placeholder.size(), nlohmann::json(truth.frames).dump());
    return text + "\n";
}

GroundTruth truthFromJsonText(const std::string& text, const std::string& name)
{
    const Locator loc { text, name };
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        loc.fail(e.byte > 0 ? e.byte - 1 : 0, "expected JSON ground truth");
    } catch (const nlohmann::json::exception&) {
        // parse() throws out_of_range 406, with no position, for a number beyond a double
        // (1e999); found by fuzz_truth.
        throw ParseError(name, 0, 0, "expected JSON ground truth: a number is out of range");
    }
    if (!doc.is_object())
        loc.fail(0, "expected an object with \"format\": \"keypose-truth\"");
    if (!doc.contains("format") || doc["format"] != kFormat)
        loc.failKey("format", "expected \"format\": \"keypose-truth\"");
    if (!doc.contains("version") || !doc["version"].is_number_integer()
        || doc["version"] != kVersion)
        loc.failKey("version", "expected \"version\": 1 (this program reads version 1)");
    GroundTruth t;
    auto text_ = [&](const char* key, bool required) -> std::string {
        if (!doc.contains(key)) {
            if (required)
                loc.fail(0, std::string("missing \"") + key + "\"");
            return {};
        }
        if (!doc[key].is_string())
            loc.failKey(key, std::string("expected \"") + key + "\" to be a string");
        return doc[key].get<std::string>();
    };
    t.clip = text_("clip", true);
    t.category = text_("category", true);
    t.madeBy = text_("made_by", true);
    t.method = text_("method", false);
    if (t.madeBy.empty())
        loc.failKey("made_by", "\"made_by\" must say who or what made the ground truth");

    if (!doc.contains("frames"))
        loc.fail(0, "missing \"frames\"");
    if (!doc["frames"].is_array())
        loc.failKey("frames", "expected \"frames\" to be a list of frame numbers");
    const size_t framesAt = loc.valueOf("frames");
    for (size_t i = 0; i < doc["frames"].size(); ++i) {
        const auto& f = doc["frames"][i];
        if (!f.is_number_integer() || f.get<long long>() < 0 || f.get<long long>() > 1'000'000'000)
            loc.fail(loc.element(framesAt, i), "expected a frame number (an integer ≥ 0)");
        const int frame = f.get<int>();
        if (!t.frames.empty() && frame <= t.frames.back())
            loc.fail(loc.element(framesAt, i), "frames must be ascending and distinct");
        t.frames.push_back(frame);
    }
    if (doc.contains("span")) {
        const auto& s = doc["span"];
        if (!s.is_array() || s.size() != 2 || !s[0].is_number() || !s[1].is_number()
            || !(s[0].get<double>() <= s[1].get<double>()))
            loc.failKey("span", "expected \"span\": [FIRST, LAST] with FIRST ≤ LAST");
        t.span = FrameSpan { s[0].get<double>(), s[1].get<double>() };
        if (!t.frames.empty()
            && (t.frames.front() < t.span->first || t.frames.back() > t.span->last))
            loc.failKey("span", "the scored span must hold every ground-truth frame");
    }
    if (doc.contains("tolerance")) {
        const auto& v = doc["tolerance"];
        if (!v.is_number() || !(v.get<double>() > 0) || !std::isfinite(v.get<double>()))
            loc.failKey("tolerance", "expected \"tolerance\" to be a positive number of frames");
        t.tolerance = v.get<double>();
    }
    if (!t.tolerance && t.frames.size() < 2)
        loc.failKey("frames", "two or more frames are needed, or a \"tolerance\"");
    if (t.frames.empty() && !t.span)
        loc.failKey("frames", "no frames: a \"span\" is needed to score anything");
    return t;
}

namespace {
bool sameFields(const GroundTruth& a, const GroundTruth& b)
{
    const auto spanOf = [](const GroundTruth& t) {
        return t.span ? std::optional(std::pair(t.span->first, t.span->last)) : std::nullopt;
    };
    return a.clip == b.clip && a.category == b.category && spanOf(a) == spanOf(b)
        && a.tolerance == b.tolerance && a.madeBy == b.madeBy && a.method == b.method;
}
std::set<int> framesOf(const std::optional<GroundTruth>& t)
{
    return t ? std::set<int>(t->frames.begin(), t->frames.end()) : std::set<int> {};
}
} // namespace

std::optional<GroundTruth> mergeTruth(const std::optional<GroundTruth>& base,
                                      const std::optional<GroundTruth>& local,
                                      const std::optional<GroundTruth>& stored)
{
    const std::set<int> frames = mergeFrames(framesOf(base), framesOf(local), framesOf(stored));
    if (frames.empty())
        return std::nullopt;
    const bool localFields = local && (!base || !sameFields(*base, *local));
    GroundTruth out = localFields || !stored ? *local : *stored;
    out.frames.assign(frames.begin(), frames.end());
    return out;
}

GroundTruth loadTruth(const std::string& path)
{
    std::string text;
    try { // a FIFO or device in place of the file: an error, never a hang
        text = readRegularFile(path);
    } catch (const ParseError& e) {
        throw std::runtime_error(path + ": error: cannot read the ground truth: " + e.message());
    }
    return truthFromJsonText(text, path);
}

void saveTruth(const std::string& path, const GroundTruth& truth)
{
    writeFileAtomically(path, truthToJsonText(truth), "the ground truth");
}

} // namespace keypose
