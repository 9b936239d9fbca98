#include "app/align_command.h"

#include "core/clipdata/clip_alignment.h"
#include "core/clipdata/folder_home.h"
#include "core/formats/clip_writer.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace keypose::cli {
namespace {

std::string cell(int frame, double fps)
{
    if (frame < 0)
        return "-";
    char buf[48];
    std::snprintf(buf, sizeof buf, "%d (%.2f s)", frame, frame / fps);
    return buf;
}

} // namespace

int runAlign(const AlignCommandOptions& options)
{
    if (options.clips.size() < 2) {
        std::fprintf(stderr, "keypose-cli: error: align needs at least two clips\n");
        return 2;
    }
    struct Loaded {
        std::string name;
        double fps = 0;
        int frames = 0;
        AlignedClip aligned;
    };
    std::vector<Loaded> clips;
    // The one pipeline over the clips' folder home (sidecar edits applied, as the window shows).
    FolderHomeOptions homeOptions;
    homeOptions.load = options.load;
    const FolderHome home(std::move(homeOptions));
    for (const std::string& path : options.clips) {
        try {
            AlignmentInput in = openForAlignment(home, ClipRef(path), options.params);
            clips.push_back({ std::filesystem::path(path).filename().string(),
                in.opened.clip->motion.fps(), in.opened.clip->motion.frameCount(),
                std::move(in.aligned) });
        } catch (const ParseError& e) {
            std::fprintf(stderr, "%s\n", e.what());
            return 1;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "%s: error: %s\n", path.c_str(), e.what());
            return 1;
        }
    }
    std::vector<AlignedClip> inputs;
    for (const Loaded& c : clips)
        inputs.push_back(c.aligned);
    AlignOptions alignOptions;
    alignOptions.mirror = options.mirror;
    const Alignment a = alignClips(inputs, alignOptions);

    if (options.jsonPath != "-") {
        std::printf("align:");
        for (size_t c = 0; c < clips.size(); ++c)
            std::printf("%s %s (%zu keyposes%s)", c ? "," : "", clips[c].name.c_str(),
                clips[c].aligned.frames.size(), a.mirrored[c] ? ", mirrored" : "");
        std::printf(": %d matched, mean pose distance %.3f body heights\n", a.matched,
            a.meanDistance);
        for (size_t r = 0; r < a.rows.size(); ++r) {
            std::printf("  %8.2f s", a.rowTimes[r]);
            for (size_t c = 0; c < clips.size(); ++c)
                std::printf("  %-16s", cell(a.rows[r][c], clips[c].fps).c_str());
            std::printf("\n");
        }
    }
    if (options.jsonPath.empty())
        return 0;

    nlohmann::json doc;
    doc["format"] = "keypose-alignment";
    doc["version"] = 1;
    doc["gap_cost"] = alignOptions.gapCost;
    doc["mirror"] = options.mirror;
    nlohmann::json jclips = nlohmann::json::array();
    for (size_t c = 0; c < clips.size(); ++c) {
        nlohmann::json knots = nlohmann::json::array();
        for (const auto& [t, common] : a.maps[c].knots)
            knots.push_back({ t, common });
        jclips.push_back({ { "path", options.clips[c] }, { "fps", clips[c].fps },
            { "frames", clips[c].frames }, { "keyposes", clips[c].aligned.frames },
            { "mirrored", bool(a.mirrored[c]) }, { "time_map", knots } });
    }
    doc["clips"] = jclips;
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& row : a.rows) {
        nlohmann::json jr = nlohmann::json::array();
        for (int f : row)
            jr.push_back(f < 0 ? nlohmann::json(nullptr) : nlohmann::json(f));
        pairs.push_back(jr);
    }
    doc["pairs"] = pairs;
    doc["common_times"] = a.rowTimes;
    doc["distances"] = a.distances;
    doc["matched"] = a.matched;
    doc["mean_distance"] = a.meanDistance;
    const std::string text = doc.dump(1) + "\n";
    if (options.jsonPath == "-") {
        std::cout << text << std::flush;
        return std::cout ? 0 : 1;
    }
    try {
        writeFileAtomically(options.jsonPath, text);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: error: cannot write the JSON output: %s\n",
            options.jsonPath.c_str(), e.what());
        return 1;
    }
    return 0;
}

} // namespace keypose::cli
