// The pose index (docs/library.md "Pose search"): every keypose's pose descriptor, loaded from
// the cache, searched by a linear scan; descriptors of frames a person added are computed on
// demand and stored. Reached from the façade as Library::poses().
#pragma once

#include "core/keypose/edits.h"
#include "core/kinematics/joint_roles.h"
#include "core/library/store.h"
#include "core/model/clip.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

namespace keypose::library {

struct LibraryState;

// Pose descriptors of `frames` (file frames; those outside the clip are skipped); none for a
// generic skeleton (no human roles).
StoredDescriptors descriptorsOf(std::int64_t clipId, const Clip& clip, const RoleMap& roles,
    const std::set<int>& frames);

class PoseIndex {
public:
    explicit PoseIndex(LibraryState& state)
        : m_state(state)
    {
    }
    PoseIndex(const PoseIndex&) = delete;
    PoseIndex& operator=(const PoseIndex&) = delete;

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
        // clip under the library's lock: it must not call back into the Library.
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
    void loadSearchData() const;
    void loadSearchDataOnce() const;
    // Index into m_entries/m_values of the stored descriptor of (clip, frame), or -1.
    long entryOf(std::int64_t clip, int frame) const;
    void completeDescriptors(std::unique_lock<std::mutex>& lock,
        const std::map<std::int64_t, KeyposeEdits>& edits,
        const std::set<std::int64_t>& missing) const;

    LibraryState& m_state;
    // Pose search data, reloaded when cache.db changed (PRAGMA data_version, any connection).
    struct Entry {
        std::int64_t clip;
        int frame;
    };
    mutable std::vector<Entry> m_entries;
    mutable std::vector<float> m_values;
    // Each clip's m_entries are contiguous (one cache row per clip): [first, last) per clip.
    mutable std::unordered_map<std::int64_t, std::pair<size_t, size_t>> m_ranges;
    mutable std::unordered_map<std::int64_t, std::vector<int>> m_automatic;
    mutable std::int64_t m_loadedVersion = -1;
    mutable int m_loadedLocalWrites = -1;
    mutable std::set<std::int64_t> m_triedDescriptors;
};

} // namespace keypose::library
