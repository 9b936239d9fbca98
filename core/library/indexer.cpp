#include "core/library/indexer.h"

#include "core/clipdata/clip_home.h"
#include "core/formats/reader_registry.h"
#include "core/formats/safe_open.h"
#include "core/keypose/extractor.h"
#include "core/library/analysis_codec.h"
#include "core/library/library_error.h"
#include "core/library/library_state.h"
#include "core/library/pose_index.h"
#include "core/library/scanner.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <thread>
#include <unistd.h>
#include <unordered_map>

namespace fs = std::filesystem;

namespace keypose::library {
namespace {

// Bump when the engine's results or the cached layout change: every clip is analysed again.
// 2: roles from the structure, noise floor; 3: pose descriptors upright (Z-up rigs), and of
// the frames a person added by hand.
constexpr int kAnalysisVersion = 3;

// What decides whether a failure is worth trying again (docs/library.md): the file's size,
// mtime, ctime (chmod, chown and rename change it) and readability, and the same of an .amc's
// skeleton. A stored failure is retried when any of them changed.
std::string failureStamp(const std::string& absPath)
{
    auto stampOf = [](const std::string& path) {
        struct stat st { };
        if (::stat(path.c_str(), &st) != 0)
            return std::string("absent");
        return std::to_string(st.st_size) + ":" + std::to_string(st.st_mtim.tv_sec) + "."
            + std::to_string(st.st_mtim.tv_nsec) + ":" + std::to_string(st.st_ctim.tv_sec) + "."
            + std::to_string(st.st_ctim.tv_nsec) + ":" + std::to_string(st.st_mode) + ":"
            + (::access(path.c_str(), R_OK) == 0 ? "r" : "-");
    };
    std::string stamp = stampOf(absPath);
    try {
        for (const std::string& companion : companionFiles(absPath))
            stamp += "|" + stampOf(companion);
    } catch (const std::exception&) {
        stamp += "|no-skeleton";
    }
    return stamp;
}

// What an analysis depends on besides the motion file: for AMC its skeleton file (by path,
// size and time: a touched .asf re-analyses its clips, docs/library.md).
std::string skeletonStamp(const std::string& absPath)
{
    try {
        std::string stamp;
        for (const std::string& companion : companionFiles(absPath)) {
            std::int64_t size = 0, mtime = 0;
            statFile(companion, size, mtime);
            stamp += fs::path(companion).filename().string() + ":" + std::to_string(size) + ":"
                + std::to_string(mtime);
        }
        return stamp;
    } catch (const std::exception&) {
        return "no-skeleton";
    }
}

// Role mappings set for a skeleton apply library-wide (issue 10); which clips have that skeleton
// is known only after parsing, so a change of the mapping file re-analyses every clip (rare: a
// person sets a mapping once per rig).
std::string mappingStamp(const std::string& dbDir)
{
    std::string text;
    try {
        const std::string path = (fs::path(dbDir) / "role_mappings.json").string();
        std::int64_t size = 0;
        const FilePtr f = openRegularFileIfExists(path, &size);
        if (!f)
            return {};
        text = readAll(f.get(), path, size);
    } catch (const std::exception&) {
        return "|mappings:unreadable"; // not a regular file: RoleMappingStore reports it
    }
    return "|mappings:" + hashText(text);
}

std::string inputKey(const StoredClip& c, const Params& p, const std::string& skeleton)
{
    std::string text
        = "v" + std::to_string(kAnalysisVersion) + "|" + c.contentHash + "|" + skeleton;
    for (const auto& [n, v] : paramsToValues(p))
        text += "|" + n + "=" + v;
    return hashText(text);
}

// The error text of a failed clip, "file:line: error: …" like `keypose-cli analyze`.
std::string problemText(const std::string& path, const std::exception& e)
{
    if (dynamic_cast<const ParseError*>(&e))
        return e.what();
    return path + ": error: " + e.what();
}

void lowerThreadPriority()
{
    // Per-thread nice on Linux: the UI and the user's other work go first.
    setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
}

struct Work {
    StoredClip clip;
    Params params;
    std::string key;
    std::string failureKey; // stored instead of `key` when the clip fails (failureStamp)
    std::vector<int> added; // frames the user made keyposes (edits): they get descriptors too
};

struct Result {
    CacheEntry entry;
    std::vector<std::uint8_t> blob;
    StoredDescriptors descriptors;
};

// Loads and analyses one clip; a failure becomes the entry's problem, never an exception.
Result analyseClip(const std::string& root, const std::string& realRoot, bool followLinks,
    const Work& w, const std::atomic<bool>* cancel, const RoleMappingStore* mappings)
{
    Result r;
    r.entry.clipId = w.clip.id;
    r.entry.inputKey = w.key;
    r.descriptors.clipId = w.clip.id;
    const std::string path = (fs::path(root) / w.clip.relPath).string();
    try {
        if (!insideRoot(root, w.clip.relPath, false))
            throw LibraryError("the path stored in the library leads outside it (not read)");
        const Clip clip = loadForLibrary(path, w.params, realRoot, followLinks);
        r.entry.frames = clip.motion.frameCount();
        r.entry.fps = clip.motion.fps();
        r.entry.joints = clip.skeleton.jointCount();
        const Params params = withRememberedMapping(w.params, clip.skeleton, mappings);
        const Analysis a = analyze(clip, params, AnalyzeControl { cancel, {} });
        r.entry.layout = a.roles.scheme;
        r.entry.automatic = a.keyposes;
        r.blob = encodeAnalysis(a);
        // Descriptors of every candidate and keypose (the frames a person is likely to add) and
        // of the frames a person did add.
        std::set<int> frames(a.keyposes.begin(), a.keyposes.end());
        for (const Candidate& c : a.candidates)
            frames.insert(c.frame);
        frames.insert(w.added.begin(), w.added.end());
        r.descriptors = descriptorsOf(w.clip.id, clip, a.roles, frames);
    } catch (const AnalysisCancelled&) {
        throw;
    } catch (const std::bad_alloc&) {
        r.entry.problem = path + ": error: out of memory while loading";
    } catch (const std::exception& e) {
        r.entry.problem = problemText(path, e);
    }
    if (!r.entry.problem.empty()) {
        r.blob.clear();
        r.entry.inputKey = w.failureKey;
    }
    return r;
}

class Indexer {
public:
    Indexer(LibraryState& state, const IndexOptions& options)
        : m_state(state)
        , m_options(options)
        , m_jobs(std::max(1,
              options.jobs > 0 ? options.jobs
                               : static_cast<int>(std::thread::hardware_concurrency())))
    {
    }
    IndexSummary run();

private:
    bool cancelled() const { return m_options.cancel && m_options.cancel->load(); }
    void runPool(int count, const std::function<void(int)>& task) const;
    // What has no result for its current inputs (new, changed, stale, or left over by a
    // cancelled or killed run); stored failures whose inputs did not change are counted.
    std::vector<Work> planWork(
        Store& store, const std::vector<StoredClip>& stored, IndexSummary& summary) const;
    // The cache of clips no longer stored goes.
    void dropStaleResults(Store& store, const std::vector<StoredClip>& stored) const;
    // Workers analyse; this thread writes their results in batches.
    void analyseAndWrite(Store& store, const std::vector<Work>& work, IndexSummary& summary) const;

    LibraryState& m_state;
    const IndexOptions& m_options;
    const int m_jobs;
};

void Indexer::runPool(int count, const std::function<void(int)>& task) const
{
    std::atomic<int> next { 0 };
    auto worker = [&] {
        if (m_options.lowPriority)
            lowerThreadPriority();
        for (int i = next++; i < count && !cancelled(); i = next++)
            task(i);
    };
    std::vector<std::jthread> pool;
    for (int t = 0; t < std::min(m_jobs, std::max(1, count)); ++t)
        pool.emplace_back(worker);
}

IndexSummary Indexer::run()
{
    IndexSummary summary;
    // The indexer's own connection: the callers' connection stays free for the UI meanwhile.
    // Every page of cache.db is checked here (quick_check), not at every open: a damaged page
    // no read touches would otherwise stay damaged for good.
    const std::unique_ptr<Store> connection = m_state.connect(true);
    Store& store = *connection;

    // 1. Scan and compare identities: path + size + mtime; a content hash for the rest.
    m_state.followLinks = store.meta("follow_links") == "1";
    identifyFiles(store, m_state.location.root, m_state.followLinks,
        [this](int count, const std::function<void(int)>& task) { runPool(count, task); },
        [this] { return cancelled(); }, summary);
    if (summary.cancelled)
        return summary;

    // 2. Analyse what has no result for its current inputs.
    const std::vector<StoredClip> stored = store.clips();
    const std::vector<Work> work = planWork(store, stored, summary);
    dropStaleResults(store, stored);
    analyseAndWrite(store, work, summary);
    std::sort(summary.failures.begin(), summary.failures.end());
    return summary;
}

std::vector<Work> Indexer::planWork(
    Store& store, const std::vector<StoredClip>& stored, IndexSummary& summary) const
{
    const std::map<std::int64_t, CacheEntry> cache
        = m_state.withCache(store, [&] { return store.cacheEntries(); });
    Params libParams;
    applyValues(libParams, store.libraryParams());
    const std::string mappings = mappingStamp(m_state.location.dbDir);
    const std::map<std::int64_t, KeyposeEdits> allEdits = store.allEdits();
    std::vector<Work> work;
    for (const StoredClip& c : stored) {
        if (c.missing) {
            ++summary.missing;
            continue;
        }
        Params p = libParams;
        applyValues(p, store.clipOverrides(c.id));
        const std::string path = m_state.abs(c.relPath);
        const std::string key = inputKey(c, p, skeletonStamp(path) + mappings);
        auto e = cache.find(c.id);
        if (e != cache.end() && e->second.problem.empty() && e->second.inputKey == key)
            continue;
        // A failure is kept under a key that also holds the file's stat (failureStamp): it is
        // tried again when that changed, or with IndexOptions::retry.
        const std::string failureKey = hashText(key + "|" + failureStamp(path));
        if (e != cache.end() && !e->second.problem.empty() && !m_options.retry
            && e->second.inputKey == failureKey) {
            ++summary.failed;
            summary.failures.emplace_back(c.relPath, e->second.problem);
            continue;
        }
        auto ed = allEdits.find(c.id);
        work.push_back({ c, p, key, failureKey,
            ed == allEdits.end() ? std::vector<int> {} : addedFrames(ed->second) });
    }
    return work;
}

void Indexer::dropStaleResults(Store& store, const std::vector<StoredClip>& stored) const
{
    std::vector<std::int64_t> keep;
    for (const StoredClip& c : stored)
        keep.push_back(c.id);
    m_state.withCache(store, [&] {
        Store::Transaction tx(store);
        store.dropCacheExcept(keep);
        tx.commit();
    });
}

void Indexer::analyseAndWrite(
    Store& store, const std::vector<Work>& work, IndexSummary& summary) const
{
    const std::string& root = m_state.location.root;
    // Workers analyse; this thread writes their results in batches (one writer per process).
    std::mutex mutex;
    std::condition_variable ready;
    std::deque<Result> results;
    int finished = 0;
    bool poolDone = false;
    const int total = static_cast<int>(work.size());
    const auto start = std::chrono::steady_clock::now();
    std::jthread producer([&] {
        runPool(total, [&](int i) {
            if (m_options.progress) {
                IndexProgress pr;
                pr.total = total;
                pr.current = work[i].clip.relPath;
                {
                    std::lock_guard lock(mutex);
                    pr.done = finished;
                }
                const double elapsed
                    = std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                          .count();
                if (pr.done > 0)
                    pr.secondsLeft = elapsed / pr.done * (total - pr.done);
                m_options.progress(pr);
            }
            try {
                Result r = analyseClip(
                    root, m_state.realRoot, m_state.followLinks, work[i], m_options.cancel, m_state.mappings.get());
                std::lock_guard lock(mutex);
                ++finished;
                results.push_back(std::move(r));
            } catch (const AnalysisCancelled&) {
            }
            ready.notify_one();
        });
        std::lock_guard lock(mutex);
        poolDone = true;
        ready.notify_one();
    });
    std::unordered_map<std::int64_t, const Work*> workById;
    for (const Work& w : work)
        workById[w.clip.id] = &w;
    for (;;) {
        std::deque<Result> batch;
        bool last = false;
        {
            std::unique_lock lock(mutex);
            ready.wait_for(lock, std::chrono::milliseconds(250),
                [&] { return poolDone || results.size() >= 32; });
            batch.swap(results);
            last = poolDone;
        }
        if (!batch.empty()) {
            m_state.withCache(store, [&] {
                Store::Transaction tx(store);
                for (const Result& r : batch)
                    store.storeResult(r.entry, r.blob, r.descriptors);
                tx.commit();
            });
            m_state.localWrites++;
            for (const Result& r : batch) {
                ++summary.analysed;
                const Work& w = *workById[r.entry.clipId];
                if (!r.entry.problem.empty()) {
                    ++summary.failed;
                    summary.failures.emplace_back(w.clip.relPath, r.entry.problem);
                }
                if (m_options.clipDone) {
                    const KeyposeEdits edits = store.edits(w.clip.id);
                    m_options.clipDone(m_state.row(w.clip, &r.entry, &edits));
                }
            }
        }
        if (last && batch.empty())
            break;
    }
    producer.join();
    if (m_options.progress && !cancelled())
        m_options.progress({ total, total, "", 0 });
    summary.cancelled = cancelled() && summary.analysed < total;
}

} // namespace

IndexSummary runIndex(LibraryState& state, const IndexOptions& options)
{
    return Indexer(state, options).run();
}

std::string analysisKey(const LibraryState& state, const StoredClip& clip, const Params& params)
{
    return inputKey(clip, params,
        skeletonStamp(state.abs(clip.relPath)) + mappingStamp(state.location.dbDir));
}

} // namespace keypose::library
