#include "core/library/library.h"

#include "core/kinematics/role_mapping_store.h"
#include "core/library/analysis_codec.h"
#include "core/library/indexer.h"
#include "core/library/library_state.h"
#include "core/library/pg_store.h"
#include "core/library/sqlite_store.h"

#include <chrono>
#include <filesystem>
#include <set>
#include <sys/stat.h>
#include <xxhash.h>

namespace fs = std::filesystem;

namespace keypose::library {

Library::Library()
    : m(std::make_unique<LibraryState>())
    , m_curating(std::make_unique<Curating>(*m))
    , m_settings(std::make_unique<LibrarySettings>(*m))
    , m_thumbnails(std::make_unique<Thumbnails>(*m))
    , m_poses(std::make_unique<PoseIndex>(*m))
    , m_files(std::make_unique<ClipFiles>(*m))
{
}
Library::~Library() = default;

std::unique_ptr<Library> Library::open(
    const std::string& root, const std::string& dbDir, const std::string& serverUrl)
{
    std::unique_ptr<Library> lib(new Library());
    lib->m->location = locate(root, dbDir);
    const Location& loc = lib->m->location;
    if (!fs::is_directory(loc.root))
        throw LibraryError(loc.root + ": error: not a folder");
    prepareDatabaseFolder(loc, dbDir.empty());
    lib->m->realRoot = canonicalOr(loc.root);
    // The backend: SQLite, or a PostgreSQL server for the user data (the cache stays local).
    if (!serverUrl.empty())
        lib->m->connect = [dbDir = loc.dbDir, serverUrl](bool) -> std::unique_ptr<Store> {
            return std::make_unique<PgStore>(serverUrl, dbDir);
        };
    else
        lib->m->connect = [dbDir = loc.dbDir](bool fullCheck) -> std::unique_ptr<Store> {
            return std::make_unique<SqliteStore>(dbDir,
                fullCheck ? SqliteStore::CacheCheck::Full : SqliteStore::CacheCheck::Quick);
        };
    lib->m->store = lib->m->connect(false);
    lib->m->followLinks = lib->m->store->meta("follow_links") == "1";
    lib->m->mappings = std::make_shared<RoleMappingStore>(loc.dbDir);
    // The root is this machine's (a server's library is mounted at other paths elsewhere).
    if (serverUrl.empty() && lib->m->store->meta("root").empty())
        lib->m->store->setMeta("root", loc.root);
    return lib;
}

std::shared_ptr<RoleMappingStore> Library::roleMappings() const
{
    return m->mappings;
}

const Location& Library::location() const
{
    return m->location;
}

IndexSummary Library::index(const IndexOptions& options)
{
    return runIndex(*m, options);
}

std::vector<ClipRow> Library::clips() const
{
    std::lock_guard lock(m->mutex);
    const auto cache = m->withCache(*m->store, [&] { return m->store->cacheEntries(); });
    const auto edits = m->store->allEdits();
    auto tags = m->store->allTags();
    const std::vector<std::int64_t> truth = m->store->clipsWithTruth();
    std::vector<ClipRow> out;
    for (const StoredClip& c : m->store->clips()) {
        auto e = cache.find(c.id);
        auto ed = edits.find(c.id);
        auto t = tags.find(c.id);
        out.push_back(m->row(c, e == cache.end() ? nullptr : &e->second,
            ed == edits.end() ? nullptr : &ed->second,
            t == tags.end() ? std::vector<std::string>() : std::move(t->second),
            std::binary_search(truth.begin(), truth.end(), c.id)));
    }
    return out;
}

std::optional<ClipRow> Library::clip(std::int64_t id) const
{
    return m->clipRow(id);
}

std::string Library::absolutePath(const ClipRow& row) const
{
    return insideRoot(m->location.root, row.relPath, false) ? m->abs(row.relPath) : std::string();
}

Clip Library::load(std::int64_t id) const
{
    std::optional<StoredClip> c;
    Params p;
    {
        std::lock_guard lock(m->mutex);
        c = m->store->clip(id);
        if (!c)
            throw LibraryError("no clip with id " + std::to_string(id));
        p = m->paramsFor(*m->store, id);
    }
    return m->load(c->relPath, p);
}

std::optional<Analysis> Library::analysis(std::int64_t id) const
{
    std::lock_guard lock(m->mutex);
    const auto c = m->store->clip(id);
    if (!c || c->missing)
        return std::nullopt;
    const Params p = m->paramsFor(*m->store, id);
    const std::string key = analysisKey(*m, *c, p);
    const auto blob = m->withCache(*m->store, [&] { return m->store->analysisBlob(id, key); });
    if (!blob)
        return std::nullopt;
    try {
        return decodeAnalysis(*blob);
    } catch (const std::exception&) {
        return std::nullopt; // a cache entry of another layout: as if not analysed
    }
}

KeyposeEdits Library::edits(std::int64_t id) const
{
    std::lock_guard lock(m->mutex);
    return m->store->edits(id);
}

namespace {
std::int64_t nowMs()
{
    return std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::system_clock::now().time_since_epoch())
        .count();
}
} // namespace

void Library::setOverride(std::int64_t id, int frame, std::optional<bool> keypose)
{
    changeOverrides(id, { { frame, keypose } });
}

void Library::changeOverrides(std::int64_t id, const std::map<int, std::optional<bool>>& changes)
{
    if (changes.empty())
        return;
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    if (!m->store->clip(id))
        throw LibraryError("no clip with id " + std::to_string(id));
    const std::int64_t now = nowMs();
    for (const auto& [frame, keypose] : changes)
        m->store->setOverride(id, frame, keypose, now);
    tx.commit();
}

void Library::resetEdits(std::int64_t id)
{
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    m->store->clearEdits(id);
    tx.commit();
}

// The generation counter of library.db (triggers on every user table, any connection) and the
// identity of role_mappings.json (rewritten by rename: a new inode and time on every change).
std::uint64_t Library::userDataStamp() const
{
    std::int64_t generation = 0;
    {
        std::lock_guard lock(m->mutex);
        // This Library's own writes left out: a window does not re-read what it just saved.
        generation = m->store->generation() - m->store->ownChanges();
    }
    struct stat st { };
    std::int64_t parts[4] = { generation, 0, 0, 0 };
    if (::stat((fs::path(m->location.dbDir) / "role_mappings.json").c_str(), &st) == 0) {
        parts[1] = static_cast<std::int64_t>(st.st_ino);
        parts[2] = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000
            + st.st_mtim.tv_nsec;
        parts[3] = st.st_size;
    }
    return XXH3_64bits(parts, sizeof parts);
}

std::optional<GroundTruth> Library::truth(std::int64_t id) const
{
    std::optional<std::string> document;
    {
        std::lock_guard lock(m->mutex);
        document = m->store->truthDocument(id);
    }
    if (!document)
        return std::nullopt;
    return truthFromJsonText(*document,
        (fs::path(m->location.dbDir) / "library.db").string() + " (truth of clip "
            + std::to_string(id) + ")");
}

void Library::setTruth(std::int64_t id, const std::optional<GroundTruth>& truth)
{
    std::optional<std::string> document;
    if (truth) {
        document = truthToJsonText(*truth);
        // What is stored must read back (e.g. one frame needs a tolerance): ParseError if not.
        truthFromJsonText(*document, "ground truth of clip " + std::to_string(id));
    }
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    if (truth && !m->store->clip(id))
        throw LibraryError("no clip with id " + std::to_string(id));
    m->store->replaceTruth(id, document);
    tx.commit();
}

void Library::changeTruth(std::int64_t id, const std::optional<GroundTruth>& base,
                          const std::optional<GroundTruth>& local)
{
    const std::string name = "ground truth of clip " + std::to_string(id);
    std::lock_guard lock(m->mutex);
    // BEGIN IMMEDIATE before the read: no other writer can come between it and the write.
    Store::Transaction tx(*m->store);
    std::optional<GroundTruth> now;
    if (const auto document = m->store->truthDocument(id)) {
        try {
            now = truthFromJsonText(*document, name);
        } catch (const ParseError&) { // unreadable: replaced by this writer's truth
        }
    }
    const std::optional<GroundTruth> merged = mergeTruth(base, local, now);
    std::optional<std::string> document;
    if (merged) {
        document = truthToJsonText(*merged);
        truthFromJsonText(*document, name); // must read back (ParseError)
        if (!m->store->clip(id))
            throw LibraryError("no clip with id " + std::to_string(id));
    }
    m->store->replaceTruth(id, document);
    tx.commit();
}

void Library::changeTruthMarks(
    std::int64_t id, const std::vector<int>& add, const std::vector<int>& remove)
{
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store); // BEGIN IMMEDIATE: nobody writes between read and write
    const auto c = m->store->clip(id);
    if (!c)
        throw LibraryError("no clip with id " + std::to_string(id));
    GroundTruth t;
    if (const auto document = m->store->truthDocument(id))
        t = truthFromJsonText(*document,
            (fs::path(m->location.dbDir) / "library.db").string() + " (truth of clip "
                + std::to_string(id) + ")");
    else {
        t.clip = fs::path(c->relPath).filename().string();
        t.madeBy = "by hand (Keypose library)";
    }
    std::set<int> frames(t.frames.begin(), t.frames.end());
    frames.insert(add.begin(), add.end());
    for (int f : remove)
        frames.erase(f);
    t.frames.assign(frames.begin(), frames.end());
    const std::string document = truthToJsonText(t);
    truthFromJsonText(document, "ground truth of clip " + std::to_string(id));
    m->store->replaceTruth(id, document);
    tx.commit();
}

void Library::setNote(std::int64_t id, const std::string& note)
{
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    m->store->setNote(id, note);
    tx.commit();
}

Params Library::clipParams(std::int64_t id) const
{
    std::lock_guard lock(m->mutex);
    return m->paramsFor(*m->store, id);
}

Curating& Library::curating() const
{
    return *m_curating;
}

LibrarySettings& Library::settings() const
{
    return *m_settings;
}

Thumbnails& Library::thumbnails() const
{
    return *m_thumbnails;
}

PoseIndex& Library::poses() const
{
    return *m_poses;
}

ClipFiles& Library::files() const
{
    return *m_files;
}

} // namespace keypose::library
