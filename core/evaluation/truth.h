// Ground-truth keyposes of one clip: "<clip>.truth.json" (docs/formats.md, "Ground truth").
#pragma once

#include "core/evaluation/fmeasure.h"

#include <optional>
#include <string>
#include <vector>

namespace keypose {

struct GroundTruth {
    std::string clip; // file name of the clip it belongs to
    std::string category; // e.g. "walk", "punch", "charleston"
    std::vector<int> frames; // 0-based file frames, ascending, distinct
    std::optional<FrameSpan> span; // scored span, inclusive file frames; default: METHOD.md's
    std::optional<double> tolerance; // frames; default 1/4 of the mean interval
    std::string madeBy; // who or what made it ("script/derive-truth 1", a name)
    std::string method; // how, one sentence ("heel strikes of the left foot", …)

    ScoreOptions scoreOptions() const { return { tolerance, span }; }
};

// "<clip>.truth.json" for CLIP in `dir`, or beside the clip when `dir` is empty.
std::string truthPathFor(const std::string& clipPath, const std::string& dir = {});
std::string truthToJsonText(const GroundTruth& truth);
// Malformed: ParseError with file:line:column (`name` is used as the file).
GroundTruth truthFromJsonText(const std::string& text, const std::string& name);
// Missing or unreadable file: std::runtime_error; malformed: ParseError.
GroundTruth loadTruth(const std::string& path);
// Three-way merge of another writer's changes to a clip's truth (as mergeEdits for keyposes):
// `base` is what this writer last read or stored, `local` what it holds now, `stored` what the
// store holds now. Marks added or removed here since `base` win; every other mark is the stored
// one; the other fields are this writer's when it changed any of them, else the stored ones.
// No marks left: nullopt (the clip has no ground truth).
std::optional<GroundTruth> mergeTruth(const std::optional<GroundTruth>& base,
                                      const std::optional<GroundTruth>& local,
                                      const std::optional<GroundTruth>& stored);

// Atomic (temp file + rename). Throws std::runtime_error on I/O failure.
void saveTruth(const std::string& path, const GroundTruth& truth);

} // namespace keypose
