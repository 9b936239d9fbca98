// A folder of clips as a library: an index of clip identities and edits (library.db, the user's)
// and a disposable cache of analyses, pose descriptors and thumbnails (cache.db). Qt-free.
// Library is the thin façade over the parts (docs/library.md "Parts"): location.h, scanner.h,
// indexer.h, pose_index.h, library_parts.h, and the store interface (store.h) whose SQLite
// implementation (sqlite_store.h) holds all the SQL.
#pragma once

#include "core/evaluation/truth.h"
#include "core/keypose/analysis.h"
#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "core/library/curation.h"
#include "core/library/library_error.h"
#include "core/library/library_parts.h"
#include "core/library/library_types.h"
#include "core/library/location.h"
#include "core/library/pose_index.h"
#include "core/model/clip.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace keypose {
class RoleMappingStore;
}
namespace keypose::library {

struct LibraryState;

class Library {
public:
    // Opens (creating when needed) both databases. A damaged library.db: throws LibraryError with
    // a clear message, the damaged file renamed aside, never replaced silently. A damaged or
    // missing cache.db: rebuilt silently. With `serverUrl` (a libpq connection string; docs/
    // library.md "Team library (PostgreSQL)"): clip identities and user data on that server
    // (PgStore), the cache local under dbDir; unreachable or not initialised: LibraryError
    // naming the server, never its password.
    static std::unique_ptr<Library> open(const std::string& root, const std::string& dbDir = {},
        const std::string& serverUrl = {});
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
    // Empty when the stored path leads outside the library (insideRoot).
    std::string absolutePath(const ClipRow& row) const;
    // The clip's file read as the indexer reads it (the clip's frame rate), refused (ParseError
    // or LibraryError) when it is not a regular file, its stored path leaves the library, or it
    // is a link to outside the library and links are not followed.
    Clip load(std::int64_t id) const;

    // The stored automatic result for a clip (cache), or nullopt when not analysed/stale.
    std::optional<Analysis> analysis(std::int64_t id) const;

    // Edits: one transaction each, each override its own row (docs/library.md, "Guarantees").
    KeyposeEdits edits(std::int64_t id) const;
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
    void setNote(std::int64_t id, const std::string& note);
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

    // Parameters: the library's and the clip's overrides (settings()), stored with each result.
    Params clipParams(std::int64_t id) const; // library params + the clip's overrides

    // The parts (library_parts.h, pose_index.h): each call one transaction, thread-safe like
    // the methods above. Moved out of Library itself (issue 15); names and meaning kept.
    Curating& curating() const; // ratings, colour labels, tags
    LibrarySettings& settings() const; // parameters per library and clip, following links
    Thumbnails& thumbnails() const; // the thumbnail cache (PNG bytes)
    PoseIndex& poses() const; // pose search: similar(), prepareSearch()
    ClipFiles& files() const; // clipByPath, sidecar import/export, forget
    using Match = PoseIndex::Match;
    using SimilarOptions = PoseIndex::SimilarOptions;

private:
    Library();
    std::unique_ptr<LibraryState> m;
    std::unique_ptr<Curating> m_curating;
    std::unique_ptr<LibrarySettings> m_settings;
    std::unique_ptr<Thumbnails> m_thumbnails;
    std::unique_ptr<PoseIndex> m_poses;
    std::unique_ptr<ClipFiles> m_files;
};

} // namespace keypose::library
