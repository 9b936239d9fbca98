// A person's edits on top of the automatic keyposes. Stored as overrides per frame, so the
// automatic result can be recomputed (new parameters, new engine) and the edits re-applied.
#pragma once

#include "core/keypose/analysis.h"

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace keypose {

struct KeyposeEdits {
    // frame -> true: is a keypose (added), false: is not (removed). Absent: automatic.
    std::map<int, bool> overrides;

    bool empty() const { return overrides.empty(); }
    bool operator==(const KeyposeEdits&) const = default;
};

// The keyposes after edits, time order.
std::vector<int> applyEdits(const std::vector<int>& automatic, const KeyposeEdits& edits);
// Sets `frame` to `keypose`; drops the override when it equals the automatic state.
void setKeypose(KeyposeEdits& edits, const std::vector<int>& automatic, int frame, bool keypose);

// Changes of single frames' overrides: true / false = that override, nullopt = back to automatic.
// What a store writes, one row (or one key) per frame — never "replace the whole set" (issue 14).
using EditChanges = std::map<int, std::optional<bool>>;
// The per-frame changes that turn `from` into `to`.
EditChanges editChanges(const KeyposeEdits& from, const KeyposeEdits& to);
void applyChanges(KeyposeEdits& edits, const EditChanges& changes);
// Three-way merge of another writer's changes (docs/library.md, "Concurrent writers"): `base` is
// what this writer last read or stored, `local` what it holds now, `stored` what the store holds
// now. A frame this writer changed since `base` keeps its value (it is written next: the last
// writer wins); every other frame takes the stored value.
KeyposeEdits mergeEdits(const KeyposeEdits& base, const KeyposeEdits& local,
                        const KeyposeEdits& stored);
// The same rule for a set of marked frames (ground truth).
std::set<int> mergeFrames(const std::set<int>& base, const std::set<int>& local,
                          const std::set<int>& stored);

// Sidecar file "<clip>.keypose.json" next to the clip (docs/formats.md).
std::string sidecarPath(const std::string& clipPath);
// The sidecar's JSON text; `clipName` is recorded so a moved sidecar can be recognised.
std::string editsToJsonText(const std::string& clipName, const KeyposeEdits& edits);
// Parses sidecar text; `name` is used in errors. Malformed: ParseError.
KeyposeEdits editsFromJsonText(const std::string& text, const std::string& name);
// Writes atomically (temp file + rename), for the CLI; the GUI writes the same text with
// QSaveFile. Throws std::runtime_error on I/O failure.
void saveEdits(const std::string& path, const std::string& clipName, const KeyposeEdits& edits);
// Missing file: empty edits. Malformed: ParseError.
KeyposeEdits loadEdits(const std::string& path);

}  // namespace keypose
