#include "core/keypose/edits.h"

#include "core/formats/safe_open.h"
#include "core/model/error.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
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

EditChanges editChanges(const KeyposeEdits& from, const KeyposeEdits& to)
{
    EditChanges out;
    for (const auto& [frame, on] : from.overrides) {
        const auto it = to.overrides.find(frame);
        if (it == to.overrides.end())
            out[frame] = std::nullopt;
        else if (it->second != on)
            out[frame] = it->second;
    }
    for (const auto& [frame, on] : to.overrides)
        if (!from.overrides.count(frame))
            out[frame] = on;
    return out;
}

void applyChanges(KeyposeEdits& edits, const EditChanges& changes)
{
    for (const auto& [frame, value] : changes) {
        if (value)
            edits.overrides[frame] = *value;
        else
            edits.overrides.erase(frame);
    }
}

KeyposeEdits mergeEdits(const KeyposeEdits& base, const KeyposeEdits& local,
                        const KeyposeEdits& stored)
{
    KeyposeEdits out = stored;
    applyChanges(out, editChanges(base, local)); // this writer's own changes win
    return out;
}

std::set<int> mergeFrames(const std::set<int>& base, const std::set<int>& local,
                          const std::set<int>& stored)
{
    std::set<int> out = stored;
    for (int f : base)
        if (!local.count(f))
            out.erase(f); // removed here
    for (int f : local)
        if (!base.count(f))
            out.insert(f); // added here
    return out;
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
    writeFileAtomically(path, editsToJsonText(clipName, edits), "the keypose edits");
}

KeyposeEdits loadEdits(const std::string& path)
{
    // Absent (or a name too long to exist): no edits. A FIFO or device: ParseError, never a hang.
    std::int64_t size = 0;
    const FilePtr f = openRegularFileIfExists(path, &size);
    if (!f)
        return {};
    return editsFromJsonText(readAll(f.get(), path, size), path);
}

}  // namespace keypose
