#include "core/keypose/edits.h"

#include "core/model/error.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace keypose {

std::vector<int> applyEdits(const std::vector<int>& automatic, const KeyposeEdits& edits)
{
    std::set<int> frames(automatic.begin(), automatic.end());
    for (const auto& [frame, on] : edits.overrides) {
        if (on)
            frames.insert(frame);
        else
            frames.erase(frame);
    }
    return {frames.begin(), frames.end()};
}

void setKeypose(KeyposeEdits& edits, const std::vector<int>& automatic, int frame, bool keypose)
{
    const bool automaticState = std::binary_search(automatic.begin(), automatic.end(), frame);
    if (keypose == automaticState)
        edits.overrides.erase(frame);
    else
        edits.overrides[frame] = keypose;
}

std::string sidecarPath(const std::string& clipPath)
{
    return clipPath + ".keypose.json";
}

std::string editsToJsonText(const std::string& clipName, const KeyposeEdits& edits)
{
    nlohmann::json added = nlohmann::json::array(), removed = nlohmann::json::array();
    for (const auto& [frame, on] : edits.overrides)
        (on ? added : removed).push_back(frame);
    const nlohmann::json doc = {
        {"format", "keypose-edits"}, {"version", 1}, {"clip", clipName},
        {"added", added},            {"removed", removed},
    };
    return doc.dump(2) + "\n";
}

KeyposeEdits editsFromJsonText(const std::string& text, const std::string& name)
{
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        // nlohmann reports a byte offset; turn it into line:column.
        const size_t at = std::min(e.byte > 0 ? e.byte - 1 : 0, text.size());
        int line = 1, column = 1;
        for (size_t i = 0; i < at; ++i) {
            if (text[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        throw ParseError(name, line, column, "expected JSON keypose edits");
    } catch (const nlohmann::json::exception&) {
        // parse() throws out_of_range 406, with no position, for a number beyond a double
        // (1e999); found by fuzz_edits.
        throw ParseError(name, 0, 0, "expected JSON keypose edits: a number is out of range");
    }
    // Not doc.value("format", ""): it throws type_error for a "format" that is not a string.
    if (!doc.is_object() || !doc.contains("format") || doc["format"] != "keypose-edits")
        throw ParseError(name, 1, 1, "expected an object with \"format\": \"keypose-edits\"");
    KeyposeEdits edits;
    auto read = [&](const char* key, bool on) {
        if (!doc.contains(key))
            return;
        if (!doc[key].is_array())
            throw ParseError(name, 0, 0, std::string("expected \"") + key + "\" to be a list of frames");
        for (const auto& f : doc[key]) {
            if (!f.is_number_integer() || f.get<long long>() < 0 || f.get<long long>() > 1'000'000'000)
                throw ParseError(name, 0, 0, std::string("expected frame numbers in \"") + key + "\"");
            edits.overrides[f.get<int>()] = on;
        }
    };
    read("removed", false);
    read("added", true);
    return edits;
}

void saveEdits(const std::string& path, const std::string& clipName, const KeyposeEdits& edits)
{
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << editsToJsonText(clipName, edits);
        out.flush();
        if (!out)
            throw std::runtime_error(tmp + ": cannot write the keypose edits");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot replace the keypose edits: " + ec.message());
    }
}

KeyposeEdits loadEdits(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return {};
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return editsFromJsonText(text, path);
}

}  // namespace keypose
