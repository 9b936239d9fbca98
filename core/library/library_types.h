// The library's plain values (docs/library.md): a clip as the UI lists it, and what an index
// run is asked and reports.
#pragma once

#include "core/library/curation.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace keypose::library {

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

} // namespace keypose::library
