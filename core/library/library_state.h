// What the library's parts share (internal to core/library): the location, the callers' store
// connection and its lock, the role mappings, and the helpers that read a clip the way the
// library reads it. The façade (library.h) owns one; every part holds a reference.
#pragma once

#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "core/library/library_types.h"
#include "core/library/location.h"
#include "core/library/store.h"
#include "core/model/clip.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace keypose {
class RoleMappingStore;
}

namespace keypose::library {

struct LibraryState {
    Location location;
    mutable std::mutex mutex; // guards `store` (the connection of the calling threads)
    std::unique_ptr<Store> store;
    // A new connection to the same databases (the indexer's own; fullCheck: every page of the
    // cache checked). The backend seam: SqliteStore today (Library::open).
    std::function<std::unique_ptr<Store>(bool fullCheck)> connect;
    std::shared_ptr<RoleMappingStore> mappings; // role_mappings.json beside library.db
    // This object's writes to cache.db (the pose index reloads after them).
    mutable std::atomic<int> localWrites { 0 };

    // Runs a step that reads or writes cache.db; when it fails because cache.db is damaged
    // (Store::cacheDamaged), the cache is rebuilt (one line on stderr) and the step run again.
    // library.db is never touched by this path.
    template <class F> auto withCache(Store& s, F&& step) const -> decltype(step())
    {
        try {
            return step();
        } catch (const std::exception& e) {
            if (!s.cacheDamaged(e))
                throw;
            s.rebuildCache(e.what());
            ++localWrites;
            return step();
        }
    }

    std::string realRoot; // the root with every link resolved
    std::atomic<bool> followLinks { false }; // library.db meta "follow_links" (--follow-links)

    std::string abs(const std::string& rel) const;
    // The file of a clip whose path came from library.db: refused when the path leaves the
    // library (a crafted rel_path such as "../../x.bvh"; docs/library.md "Hostile folders").
    std::string clipPath(const std::string& rel) const;
    Clip load(const std::string& rel, const Params& p) const;
    Params paramsFor(const Store& s, std::int64_t id) const; // library params + the clip's
    // The clip's row as Library::clip gives it (takes the lock).
    std::optional<ClipRow> clipRow(std::int64_t id) const;
    ClipRow row(const StoredClip& c, const CacheEntry* e, const KeyposeEdits* edits,
        std::vector<std::string> tags = {}, bool hasTruth = false) const;
};

// Params as NAME=VALUE rows (Params::set names, "map.ROLE" for the role map) and back.
NameValues paramsToValues(const Params& p);
void applyValues(Params& p, const NameValues& values);
// The clip as the library reads it: at the library's or the clip's frame rate override. Unless
// `followLinks`, a clip or companion file that resolves to outside the library is refused
// before anything is read.
Clip loadForLibrary(
    const std::string& path, const Params& params, const std::string& realRoot, bool followLinks);
// The frames the edits make keyposes.
std::vector<int> addedFrames(const KeyposeEdits& edits);

} // namespace keypose::library
