// Where one clip's data lives (issue 15): its file, its parameters, its annotations (keypose
// edits and ground truth — two kinds of annotation over one store), its note, the role mapping
// remembered for its skeleton, its cached analysis, and a stamp that changes when another writer
// changed its user data. Implementations: FolderHome (sidecars beside the clip, the per-user
// fallback for a read-only folder), library::LibraryHome (library.db / cache.db), DemoHome (in
// memory). Errors are exceptions with a message for a person (ParseError carries file:line).
#pragma once

#include "core/clipdata/clip_ref.h"
#include "core/evaluation/truth.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/analysis.h"
#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "core/model/clip.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace keypose {

class RoleMappingStore;

enum class AnnotationKind { Edits, Truth };
// "edits", "ground truth" (for messages).
const char* annotationName(AnnotationKind kind);

class ClipHome {
public:
    virtual ~ClipHome() = default;

    // The clip's file read as this home reads it (a library: the library's frame rate, inside
    // the library only). `params.fps` > 0 overrides the file's rate. Throws ParseError.
    virtual Clip load(const ClipRef& ref, const Params& params) const = 0;
    // The parameters this clip is analysed with (a library: its parameters + the clip's
    // overrides; a folder: the ones it was made with).
    virtual Params params(const ClipRef& ref) const = 0;
    // The stored automatic result for these parameters, or nullopt when there is none or it is
    // stale (another version of the file, other parameters).
    virtual std::optional<Analysis> cachedAnalysis(
        const ClipRef& ref, const Params& params) const = 0;

    // Where an annotation of the clip is read and written, as a person would name it (empty:
    // nowhere, the demo); true when that is not the usual place (a read-only folder's
    // per-user fallback).
    virtual std::string location(const ClipRef& ref, AnnotationKind kind) const = 0;
    virtual bool isFallback(const ClipRef& ref, AnnotationKind kind) const = 0;
    // The stored edits; empty when there are none yet.
    virtual KeyposeEdits edits(const ClipRef& ref) const = 0;
    // These per-frame changes stored on top of what is stored now, atomically; frames not
    // named keep whatever another writer stored for them.
    virtual void changeEdits(const ClipRef& ref, const EditChanges& changes) = 0;
    // The stored ground truth, or nullopt.
    virtual std::optional<GroundTruth> truth(const ClipRef& ref) const = 0;
    // The change from `base` (what the caller last read or stored) to `local` applied to what
    // is stored now (mergeTruth), atomically; no marks left removes the stored truth.
    virtual void changeTruth(const ClipRef& ref, const std::optional<GroundTruth>& base,
        const std::optional<GroundTruth>& local)
        = 0;

    // The user's note ("" when none; a folder keeps none).
    virtual std::string note(const ClipRef& ref) const = 0;
    virtual void setNote(const ClipRef& ref, const std::string& note) = 0;

    // Role mappings remembered per skeleton; null when this home has none.
    virtual std::shared_ptr<RoleMappingStore> roleMappings() const = 0;
    // Changes whenever another writer changed user data this home holds (0: never noticed).
    virtual std::uint64_t userDataStamp() const = 0;
};

// The one lookup of a remembered role mapping: `params` as given when they carry a mapping of
// their own, else with the mapping remembered for the clip's skeleton (same joint names and
// hierarchy). An unreadable mapping file is not this clip's problem: params unchanged — unless
// `strict` (the CLI's explicit --mapping-store), when its ParseError is thrown.
Params withRememberedMapping(
    Params params, const Skeleton& skeleton, const RoleMappingStore* mappings, bool strict = false);

// Field by field (GroundTruth has no operator==).
bool sameTruth(const std::optional<GroundTruth>& a, const std::optional<GroundTruth>& b);
// Why `truth` cannot be stored as docs/formats.md says (one mark and no tolerance, a mark
// outside the scored span, a document that would not read back), or "".
std::string truthProblem(const GroundTruth& truth);

} // namespace keypose
