// A folder of clips as a library: an index of clip identities and edits (library.db, the user's)
// and a disposable cache of analyses, pose descriptors and thumbnails (cache.db). Qt-free; all
// SQL lives in core/library/store.cpp (docs/library.md).
#pragma once

#include "core/evaluation/truth.h"
#include "core/library/curation.h"
#include "core/keypose/analysis.h"
#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "core/model/clip.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace keypose::library {

class Store;

// The library cannot be used (damaged library.db, no writable place for the databases, …).
// what() is "path: error: message".
class LibraryError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Where a library's two databases live: <root>/.keypose/ when writable, else a per-user data
// folder keyed by the root's absolute path; `dbDir` overrides.
struct Location {
    std::string root; // absolute library folder
    std::string dbDir; // folder holding library.db (user data) and cache.db (disposable)
    bool fallback = false; // true when the root was not writable
    // With no XDG_DATA_HOME, HOME or XDG_RUNTIME_DIR: /tmp/keypose-<uid>, which open() makes
    // with mode 0700 and refuses unless it is this user's and 0700. Empty otherwise.
    std::string privateBase;
};
// Does not create anything. Per-user folder: $XDG_DATA_HOME/keypose/libraries/<16 hex digits of
// XXH3-64 of the absolute root>/, else ~/.local/share/keypose/libraries/<…>/.
// else $XDG_RUNTIME_DIR/keypose/…, else /tmp/keypose-<uid>/keypose/… (privateBase).
Location locate(const std::string& root, const std::string& dbDirOverride = {});

// True when `rel`, a path read from database content, names something inside `root`: not empty,
// not absolute, no ".." component, no NUL byte, and (resolveLinks) the resolved path still under
// the resolved root. Every path made from library.db content goes through it (issue 14).
bool insideRoot(const std::string& root, const std::string& rel, bool resolveLinks = true);

struct ClipRow { // one clip as the UI lists it (plain value; cheap to copy)
    std::int64_t id = 0; // stable clip id (survives rename/move via content hash)
    std::string relPath; // relative to root, '/' separated
    std::string format; // "bvh", "asf-amc"
    std::int64_t size = 0;
    std::int64_t mtimeNs = 0;
    int frames = 0;
    double fps = 0;
    double duration = 0; // seconds
    int joints = 0;
    std::string layout; // skeleton layout / role scheme, e.g. "cmu-cgspeed-mb"
    std::vector<int> keyposes; // after edits, time order (empty until analysed)
    int automaticKeyposes = 0;
    std::vector<int> automatic; // the automatic keyposes (before edits), time order
    bool edited = false;
    bool missing = false; // file gone; edits kept
    bool analysed = false;
    std::string problem; // error text for a bad file ("file:line: error: …"), else empty
    std::string note; // the user's note (library.db)
    // Curating (issue 17, library.db): stars 0–5, colour label, tags sorted without regard to
    // case; whether the clip has ground truth stored.
    int rating = 0;
    ColourLabel label = ColourLabel::None;
    std::vector<std::string> tags;
    bool hasTruth = false;
};

struct IndexProgress {
    int done = 0;
    int total = 0;
    std::string current;
    double secondsLeft = -1;
};

struct IndexSummary {
    int added = 0, changed = 0, unchanged = 0, moved = 0, missing = 0, failed = 0;
    int analysed = 0; // clips (re)analysed by this run (new, changed, stale or resumed)
    std::vector<std::pair<std::string, std::string>> failures; // relPath, error
    // Clip names not indexed on purpose (docs/library.md "Hostile folders"): a FIFO or device,
    // a link to outside the library, a broken link. relPath, why.
    std::vector<std::pair<std::string, std::string>> skipped;
    bool cancelled = false;
};

struct IndexOptions {
    int jobs = 0; // 0 = all cores
    const std::atomic<bool>* cancel = nullptr;
    std::function<void(const IndexProgress&)> progress; // from worker threads; must be cheap
    std::function<void(const ClipRow&)> clipDone; // a clip was (re)analysed or failed
    bool lowPriority = true; // workers run at nice +10
    // Analyse every failed clip again. Without it a failure is retried when the file's (or its
    // .asf's) size, mtime, ctime or readability changed since it failed.
    bool retry = false;
};

}  // namespace keypose::library
namespace keypose {
class RoleMappingStore;
}
namespace keypose::library {

class Library {
public:
    // Opens (creating when needed) both databases. A damaged library.db: throws LibraryError with
    // a clear message, the damaged file renamed aside, never replaced silently. A damaged or
    // missing cache.db: rebuilt silently.
    static std::unique_ptr<Library> open(const std::string& root, const std::string& dbDir = {});
    // Role mappings set per skeleton, library-wide (role_mappings.json beside library.db): the
    // indexer analyses every clip of a mapped skeleton with its mapping, and the library
    // window's clip view uses the same store.
    std::shared_ptr<RoleMappingStore> roleMappings() const;
    ~Library();
    Library(const Library&) = delete;
    Library& operator=(const Library&) = delete;
    const Location& location() const;

    // Scan + analyse what is new/changed (resumable: a killed run continues where it stopped).
    // Thread-safe against the other methods (one connection per call site, WAL).
    IndexSummary index(const IndexOptions& options = {});
    std::vector<ClipRow> clips() const; // every clip, by relPath
    std::optional<ClipRow> clip(std::int64_t id) const;
    std::optional<ClipRow> clipByPath(const std::string& relPath) const;
    // Empty when the stored path leads outside the library (insideRoot).
    std::string absolutePath(const ClipRow& row) const;
    // The clip's file read as the indexer reads it (the clip's frame rate), refused (ParseError
    // or LibraryError) when it is not a regular file, its stored path leaves the library, or it
    // is a link to outside the library and links are not followed.
    Clip load(std::int64_t id) const;
    // Whether symlinks to outside the library are indexed and read (library.db meta
    // "follow_links"; `keypose-cli index --follow-links` / `--no-follow-links`). Default false.
    bool followLinks() const;
    void setFollowLinks(bool follow);

    // The stored automatic result for a clip (cache), or nullopt when not analysed/stale.
    std::optional<Analysis> analysis(std::int64_t id) const;

    // Edits: one transaction each, each override its own row (docs/library.md, "Guarantees").
    KeyposeEdits edits(std::int64_t id) const;
    // Replaces the clip's whole set: a second writer's edits in between are lost. Only for
    // importing a sidecar into a new clip (and the library window until it saves per frame);
    // every other edit goes through setOverride / changeOverrides / resetEdits.
    void setEdits(std::int64_t id, const KeyposeEdits& edits);
    // One frame's override, stored as that row alone (insert, update or delete) in one
    // transaction; nullopt = back to automatic. Last writer wins per frame.
    void setOverride(std::int64_t id, int frame, std::optional<bool> keypose);
    // Several single-frame changes in one transaction, one row each (the window's save).
    void changeOverrides(std::int64_t id, const std::map<int, std::optional<bool>>& changes);
    // Every override of the clip dropped, in one statement ("reset").
    void resetEdits(std::int64_t id);
    // Changes whenever another connection (another Library, another process) commits user
    // data to library.db (edits, truth, notes, parameters, clip rows, role mappings); this
    // Library's own writes through its connection leave it as it was. Cheap (no scan): polled
    // on a timer.
    std::uint64_t userDataStamp() const;
    // Writes the clip's edits to a sidecar (default: "<clip>.keypose.json" beside it).
    void exportEdits(std::int64_t id, const std::string& sidecar = {}) const;
    void setNote(std::int64_t id, const std::string& note);
    // Curating (issue 17): each call is one transaction over the clips given (a multi-selection,
    // the CLI's CLIP…), one row written per clip — an UPDATE of its rating or label column, a
    // tag row inserted or deleted — never a clip's whole set replaced, so writers of other
    // clips, columns or tags never lose theirs. Each bumps userDataStamp(). LibraryError for a
    // rating outside 0–5, an unknown clip id (nothing stored), or a tag normaliseTag refuses.
    void setRating(const std::vector<std::int64_t>& ids, int rating);
    void setLabel(const std::vector<std::int64_t>& ids, ColourLabel label);
    // The tag as normaliseTag makes it; a clip that has it in another case keeps its spelling.
    void addTag(const std::vector<std::int64_t>& ids, const std::string& tag);
    void removeTag(const std::vector<std::int64_t>& ids, const std::string& tag);
    // The clip's rating, label and tags (a clip that does not exist: LibraryError).
    Curation curation(std::int64_t id) const;
    // Every tag used in the library, once (the first spelling, sorted without regard to case).
    std::vector<std::string> allTags() const;
    // Ground truth (docs/formats.md, "Ground truth"), one transaction each. A stored document
    // that no longer parses throws keypose::ParseError naming the clip. nullopt: none (setTruth
    // with nullopt deletes it).
    std::optional<GroundTruth> truth(std::int64_t id) const;
    void setTruth(std::int64_t id, const std::optional<GroundTruth>& truth);
    // The change from `base` (what the caller last read or stored) to `local`, applied to the
    // stored truth in one write transaction (mergeTruth): marks another writer added or removed
    // meanwhile are kept. ParseError when the merged truth would not read back.
    void changeTruth(std::int64_t id, const std::optional<GroundTruth>& base,
                     const std::optional<GroundTruth>& local);
    // Marks added and removed, applied to the document stored now inside one write transaction,
    // so that two writers adding different marks both keep theirs. No truth yet: a new one for
    // the clip. ParseError (nothing stored) when the result would not read back.
    void changeTruthMarks(
        std::int64_t id, const std::vector<int>& add, const std::vector<int>& remove);
    // Drops a missing clip and its edits for good (`keypose-cli forget`). False if not missing.
    bool forget(std::int64_t id);

    // Parameters per library and per clip (override), stored with each result.
    Params libraryParams() const;
    // Replaces every stored parameter with `p`'s: a concurrent change of another parameter is
    // lost; setLibraryParam changes one.
    void setLibraryParams(const Params& p);
    // One NAME=VALUE (Params::set names) stored as that row alone; AnalysisError when invalid.
    void setLibraryParam(const std::string& name, const std::string& value);
    // Several NAME=VALUE rows in one transaction, validated together (`index --param …`).
    void changeLibraryParams(const std::vector<std::pair<std::string, std::string>>& changes);
    Params clipParams(std::int64_t id) const; // library params + the clip's overrides
    // The clip's overrides as NAME=VALUE pairs (Params::set names); empty = none. Replaces the
    // clip's whole set; setClipParam changes one.
    void setClipOverrides(
        std::int64_t id, const std::vector<std::pair<std::string, std::string>>& o);
    // One override of a clip stored as that row alone (nullopt: back to the library's value);
    // AnalysisError when invalid.
    void setClipParam(
        std::int64_t id, const std::string& name, const std::optional<std::string>& value);
    // Several of the clip's overrides, one row each, in one transaction, validated together
    // with the clip's other parameters (the library window's Re-analyse with Parameters…);
    // the clip's other overrides are kept. AnalysisError when invalid, LibraryError for an
    // unknown clip; nothing stored then.
    void changeClipParams(
        std::int64_t id, const std::vector<std::pair<std::string, std::string>>& changes);

    // Thumbnails cache (PNG bytes), keyed by clip, frame, size; the GUI renders them.
    std::optional<std::vector<unsigned char>> thumbnail(std::int64_t id, int frame, int size) const;
    void storeThumbnail(
        std::int64_t id, int frame, int size, const std::vector<unsigned char>& png);

    // Pose search (docs/library.md): every keypose of the library ranked by pose distance.
    struct Match {
        std::int64_t clip;
        int frame;
        double distance;
        bool mirrored;
    };
    std::vector<Match> similar(
        std::int64_t clip, int frame, int top = 50, bool mirror = false) const;
    // What a search keeps (issue 17: the first 18 of 60 results came from the query's clip).
    // Applied in this order: `accept`, then the query's clip left out, then one match per clip
    // (its nearest keypose), then the first `top` by distance.
    struct SimilarOptions {
        int top = 50;
        bool mirror = false;
        bool excludeQueryClip = false; // no match from the query's own clip
        bool bestPerClip = false;      // only each clip's nearest keypose
        // The clips allowed (the library window's filters); empty: every clip. Called once per
        // clip under the library's lock: it must not call back into this Library.
        std::function<bool(std::int64_t clip)> accept;
    };
    std::vector<Match> similar(std::int64_t clip, int frame, const SimilarOptions& options) const;
    // Loads the search data (every descriptor) now, so that the first similar() is as fast as
    // the next ones; the library window calls it on a worker right after opening. True once the
    // data is loaded and this object has not written to cache.db since (another process's
    // writes are noticed by the next search, PRAGMA data_version).
    void prepareSearch() const;
    bool searchPrepared() const;

private:
    Library();
    struct Impl;
    std::unique_ptr<Impl> m;
};

} // namespace keypose::library
