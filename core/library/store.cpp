#include "core/library/store.h"

#include "core/library/library.h"
#include "core/library/pose_descriptor.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace keypose::library {
namespace {

// Schema history. Version 1: identities and edits. Version 2 (migrateV1toV2): notes, parameters
// per library and per clip. Version 3 (migrateV2toV3): ground truth per clip.
constexpr const char* kLibraryV1 = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE clips(
  id INTEGER PRIMARY KEY,
  rel_path TEXT NOT NULL UNIQUE,
  format TEXT NOT NULL,
  size INTEGER NOT NULL,
  mtime_ns INTEGER NOT NULL,
  content_hash TEXT NOT NULL,
  missing INTEGER NOT NULL DEFAULT 0);
CREATE INDEX clips_hash ON clips(content_hash);
CREATE TABLE edits(
  clip_id INTEGER NOT NULL REFERENCES clips(id) ON DELETE CASCADE,
  frame INTEGER NOT NULL,
  keypose INTEGER NOT NULL,
  PRIMARY KEY(clip_id, frame));
PRAGMA user_version = 1;
)sql";

constexpr const char* kMigrateV1toV2 = R"sql(
ALTER TABLE clips ADD COLUMN note TEXT NOT NULL DEFAULT '';
CREATE TABLE library_params(name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE clip_params(
  clip_id INTEGER NOT NULL REFERENCES clips(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY(clip_id, name));
PRAGMA user_version = 2;
)sql";

// One row per clip that has ground truth: the `<clip>.truth.json` document itself (docs/formats.md,
// "Ground truth"), so the database and the file never disagree on what a field means.
constexpr const char* kMigrateV2toV3 = R"sql(
CREATE TABLE truth(
  clip_id INTEGER PRIMARY KEY REFERENCES clips(id) ON DELETE CASCADE,
  document TEXT NOT NULL);
PRAGMA user_version = 3;
)sql";

// The cache has no migrations: another version is dropped and rebuilt.
constexpr const char* kCacheDdl = R"sql(
CREATE TABLE cache.results(
  clip_id INTEGER PRIMARY KEY,
  input_key TEXT NOT NULL,
  frames INTEGER NOT NULL,
  fps REAL NOT NULL,
  joints INTEGER NOT NULL,
  layout TEXT NOT NULL,
  automatic BLOB,
  problem TEXT NOT NULL,
  analysis BLOB);
CREATE TABLE cache.descriptors(clip_id INTEGER PRIMARY KEY, frames BLOB NOT NULL,
  vals BLOB NOT NULL);
CREATE TABLE cache.thumbnails(clip_id INTEGER NOT NULL, frame INTEGER NOT NULL,
  size INTEGER NOT NULL, png BLOB NOT NULL, PRIMARY KEY(clip_id, frame, size));
PRAGMA cache.user_version = 1;
)sql";

[[noreturn]] void fail(sqlite3* db, const std::string& what)
{
    throw LibraryError(what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
}

// One prepared statement; columns and parameters 0-based / 1-based as in SQLite.
class Stmt {
public:
    Stmt(sqlite3* db, const char* sql)
        : m_db(db)
    {
        if (sqlite3_prepare_v2(db, sql, -1, &m_stmt, nullptr) != SQLITE_OK)
            fail(db, std::string("cannot prepare '") + sql + "'");
    }
    ~Stmt() { sqlite3_finalize(m_stmt); }
    Stmt& bind(int i, std::int64_t v)
    {
        sqlite3_bind_int64(m_stmt, i, v);
        return *this;
    }
    Stmt& bind(int i, int v)
    {
        sqlite3_bind_int(m_stmt, i, v);
        return *this;
    }
    Stmt& bind(int i, double v)
    {
        sqlite3_bind_double(m_stmt, i, v);
        return *this;
    }
    Stmt& bind(int i, const std::string& v)
    {
        sqlite3_bind_text(m_stmt, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
        return *this;
    }
    Stmt& bindBlob(int i, const void* data, size_t bytes)
    {
        sqlite3_bind_blob64(m_stmt, i, bytes ? data : "", bytes, SQLITE_TRANSIENT);
        return *this;
    }
    bool step() // true: a row is ready
    {
        const int rc = sqlite3_step(m_stmt);
        if (rc == SQLITE_ROW)
            return true;
        if (rc != SQLITE_DONE)
            fail(m_db, "database error");
        return false;
    }
    void run()
    {
        step();
        sqlite3_reset(m_stmt);
    }
    std::int64_t i64(int c) const { return sqlite3_column_int64(m_stmt, c); }
    int i32(int c) const { return sqlite3_column_int(m_stmt, c); }
    double f64(int c) const { return sqlite3_column_double(m_stmt, c); }
    std::string text(int c) const
    {
        const auto* p = sqlite3_column_text(m_stmt, c);
        return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(m_stmt, c))
                 : "";
    }
    template <class T> std::vector<T> blob(int c) const
    {
        const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(m_stmt, c));
        const int n = sqlite3_column_bytes(m_stmt, c);
        std::vector<T> out(n / sizeof(T));
        if (p && n)
            std::memcpy(out.data(), p, out.size() * sizeof(T));
        return out;
    }
    bool isNull(int c) const { return sqlite3_column_type(m_stmt, c) == SQLITE_NULL; }

private:
    sqlite3* m_db;
    sqlite3_stmt* m_stmt = nullptr;
};

void execOn(sqlite3* db, const char* sql)
{
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err ? err : "unknown error";
        sqlite3_free(err);
        throw LibraryError(msg);
    }
}

// Every connection: WAL (readers never block the writer), foreign keys, and a generous busy
// timeout so the app and the CLI on one library wait for each other instead of failing.
void configure(sqlite3* db, const char* schema)
{
    sqlite3_busy_timeout(db, 30000);
    const std::string s = schema;
    execOn(db, ("PRAGMA " + s + ".journal_mode=WAL; PRAGMA " + s + ".synchronous=NORMAL;").c_str());
}

// An empty main file is a new database to SQLite: damage unless its pages are all still in the
// -wal file (a fresh WAL database before its first checkpoint). Anything else is left to SQLite
// (quick_check). Only stat() here: opening and closing another descriptor on a database file
// would drop this process's POSIX locks on it, and another process could then checkpoint and
// delete a WAL still in use here.
bool looksLikeSqlite(const std::string& path)
{
    std::error_code ec;
    if (fs::file_size(path, ec) == 0 && !ec)
        return fs::file_size(path + "-wal", ec) > 0 && !ec;
    return true;
}

// "ok" from PRAGMA quick_check, else the first problem (or the error that stopped it).
std::string quickCheck(sqlite3* db, const char* schema)
{
    try {
        Stmt s(db, (std::string("PRAGMA ") + schema + ".quick_check").c_str());
        return s.step() ? s.text(0) : "no result";
    } catch (const LibraryError& e) {
        return e.what();
    }
}

void removeDbFiles(const std::string& path)
{
    std::error_code ec;
    for (const char* suffix : { "", "-wal", "-shm" })
        fs::remove(path + suffix, ec);
}

std::string timestamp()
{
    const std::time_t t = std::time(nullptr);
    std::tm tm {};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
    return buf;
}

} // namespace

const char* Store::libraryDdlV1()
{
    return kLibraryV1;
}

const char* Store::libraryMigrationV1toV2()
{
    return kMigrateV1toV2;
}

// Held while a process checks, creates, migrates or repairs the files, so that two processes
// opening one library at once never take each other's half-made file for a damaged one.
class OpenLock {
public:
    explicit OpenLock(const std::string& dbDir)
        // O_NOFOLLOW: a planted symlink is never followed to create or lock its target.
        : m_fd(::open((fs::path(dbDir) / "open.lock").c_str(),
            O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644))
    {
        if (m_fd >= 0)
            while (::flock(m_fd, LOCK_EX) != 0 && errno == EINTR) { }
    }
    ~OpenLock()
    {
        if (m_fd >= 0)
            ::close(m_fd); // releases the lock
    }

private:
    int m_fd;
};

Store::Store(const std::string& dbDir)
{
    const OpenLock lock(dbDir);
    m_libraryPath = (fs::path(dbDir) / "library.db").string();
    openLibrary(m_libraryPath);
    try {
        openCache((fs::path(dbDir) / "cache.db").string());
    } catch (...) {
        sqlite3_close_v2(m_db);
        throw;
    }
}

Store::~Store()
{
    sqlite3_close_v2(m_db);
}

void Store::openLibrary(const std::string& path)
{
    std::error_code ec;
    const bool existed = fs::exists(path, ec);
    // An empty or foreign file would be taken by SQLite as a new database: refuse instead.
    std::string problem;
    if (existed && !looksLikeSqlite(path))
        problem = "the file is empty";
    if (problem.empty()) {
        if (sqlite3_open_v2(path.c_str(), &m_db,
                SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr)
            != SQLITE_OK) {
            const std::string msg = m_db ? sqlite3_errmsg(m_db) : "out of memory";
            sqlite3_close_v2(m_db);
            m_db = nullptr;
            throw LibraryError(path + ": error: cannot open the library database: " + msg);
        }
        if (existed) {
            const std::string check = quickCheck(m_db, "main");
            if (check != "ok")
                problem = check;
        }
    }
    if (!problem.empty()) {
        // Kept aside, never replaced silently: the user decides what to do with it.
        sqlite3_close_v2(m_db);
        m_db = nullptr;
        const std::string aside = path + ".damaged-" + timestamp();
        fs::rename(path, aside, ec);
        for (const char* suffix : { "-wal", "-shm" })
            if (fs::exists(path + suffix))
                fs::rename(path + suffix, aside + suffix, ec);
        throw LibraryError(path + ": error: the library database is damaged (" + problem
            + "); it was moved to " + aside
            + " and a new, empty library will be made on the next open");
    }
    try {
        configure(m_db, "main");
        execOn(m_db, "PRAGMA foreign_keys=ON");
        Stmt v(m_db, "PRAGMA user_version");
        v.step();
        const int version = v.i32(0);
        if (version > kLibraryVersion)
            throw LibraryError("made by a newer Keypose (schema " + std::to_string(version)
                + ", this one reads up to " + std::to_string(kLibraryVersion) + ")");
        if (version < kLibraryVersion) {
            execOn(m_db, "BEGIN IMMEDIATE");
            try {
                // Re-read under the write lock: another process may have migrated meanwhile.
                Stmt again(m_db, "PRAGMA user_version");
                again.step();
                const int now = again.i32(0);
                if (now == 0)
                    execOn(m_db, kLibraryV1);
                if (now <= 1)
                    execOn(m_db, kMigrateV1toV2);
                if (now <= 2)
                    execOn(m_db, kMigrateV2toV3);
                execOn(m_db, "COMMIT");
            } catch (...) {
                sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
                throw;
            }
        }
    } catch (const LibraryError& e) {
        sqlite3_close_v2(m_db);
        m_db = nullptr;
        throw LibraryError(path + ": error: " + e.what());
    }
}

void Store::openCache(const std::string& path)
{
    // Checked on a connection of its own; anything wrong: deleted and made again, silently.
    auto usable = [&] {
        if (!fs::exists(path))
            return false;
        if (!looksLikeSqlite(path))
            return false;
        sqlite3* c = nullptr;
        bool ok = sqlite3_open_v2(path.c_str(), &c, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK;
        // Not quick_check: it reads every page (60 MB for 2,500 clips, most of a re-index).
        // A foreign file fails on the first read; a truncated one has fewer bytes than its
        // header's page count says (with no WAL that could hold the rest).
        if (ok) {
            sqlite3_busy_timeout(c, 30000);
            try {
                Stmt v(c, "PRAGMA user_version");
                ok = v.step() && v.i32(0) == kCacheVersion;
                Stmt pages(c, "PRAGMA page_count");
                Stmt pageSize(c, "PRAGMA page_size");
                std::error_code ec;
                if (ok && pages.step() && pageSize.step() && !fs::exists(path + "-wal", ec))
                    ok = pages.i64(0) * pageSize.i64(0)
                        <= static_cast<std::int64_t>(fs::file_size(path, ec));
            } catch (const LibraryError&) {
                ok = false;
            }
        }
        sqlite3_close_v2(c);
        return ok;
    };
    const bool fresh = !usable();
    if (fresh)
        removeDbFiles(path);
    Stmt attach(m_db, "ATTACH DATABASE ?1 AS cache");
    attach.bind(1, path).run();
    configure(m_db, "cache");
    if (fresh) {
        execOn(m_db, "BEGIN IMMEDIATE");
        Stmt v(m_db, "PRAGMA cache.user_version");
        v.step();
        if (v.i32(0) == 0)
            execOn(m_db, kCacheDdl);
        execOn(m_db, "COMMIT");
    }
}

void Store::exec(const char* sql)
{
    execOn(m_db, sql);
}

Store::Transaction::Transaction(Store& store)
    : m_store(store)
{
    store.exec("BEGIN IMMEDIATE");
}

Store::Transaction::~Transaction()
{
    if (!m_done)
        sqlite3_exec(m_store.m_db, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Store::Transaction::commit()
{
    m_store.exec("COMMIT");
    m_done = true;
}

std::string Store::meta(const std::string& key) const
{
    Stmt s(m_db, "SELECT value FROM meta WHERE key = ?1");
    s.bind(1, key);
    return s.step() ? s.text(0) : "";
}

void Store::setMeta(const std::string& key, const std::string& value)
{
    Stmt(m_db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?1, ?2)")
        .bind(1, key)
        .bind(2, value)
        .run();
}

namespace {
constexpr const char* kClipColumns
    = "SELECT id, rel_path, format, size, mtime_ns, content_hash, missing, note FROM clips";

StoredClip readClip(const Stmt& s)
{
    return { s.i64(0), s.text(1), s.text(2), s.i64(3), s.i64(4), s.text(5), s.i32(6) != 0,
        s.text(7) };
}
} // namespace

std::vector<StoredClip> Store::clips() const
{
    Stmt s(m_db, (std::string(kClipColumns) + " ORDER BY rel_path").c_str());
    std::vector<StoredClip> out;
    while (s.step())
        out.push_back(readClip(s));
    return out;
}

std::optional<StoredClip> Store::clip(std::int64_t id) const
{
    Stmt s(m_db, (std::string(kClipColumns) + " WHERE id = ?1").c_str());
    s.bind(1, id);
    if (!s.step())
        return std::nullopt;
    return readClip(s);
}

std::int64_t Store::insertClip(const StoredClip& c)
{
    Stmt(m_db,
        "INSERT INTO clips(rel_path, format, size, mtime_ns, content_hash, missing, note) "
        "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7)")
        .bind(1, c.relPath)
        .bind(2, c.format)
        .bind(3, c.size)
        .bind(4, c.mtimeNs)
        .bind(5, c.contentHash)
        .bind(6, c.missing ? 1 : 0)
        .bind(7, c.note)
        .run();
    return sqlite3_last_insert_rowid(m_db);
}

void Store::updateClip(const StoredClip& c)
{
    Stmt(m_db,
        "UPDATE clips SET rel_path = ?2, format = ?3, size = ?4, mtime_ns = ?5, "
        "content_hash = ?6, missing = ?7 WHERE id = ?1")
        .bind(1, c.id)
        .bind(2, c.relPath)
        .bind(3, c.format)
        .bind(4, c.size)
        .bind(5, c.mtimeNs)
        .bind(6, c.contentHash)
        .bind(7, c.missing ? 1 : 0)
        .run();
}

void Store::setMissing(std::int64_t id, bool missing)
{
    Stmt(m_db, "UPDATE clips SET missing = ?2 WHERE id = ?1")
        .bind(1, id)
        .bind(2, missing ? 1 : 0)
        .run();
}

void Store::setNote(std::int64_t id, const std::string& note)
{
    Stmt(m_db, "UPDATE clips SET note = ?2 WHERE id = ?1").bind(1, id).bind(2, note).run();
}

void Store::deleteClip(std::int64_t id)
{
    Stmt(m_db, "DELETE FROM clips WHERE id = ?1").bind(1, id).run();
    dropCache(id);
}

KeyposeEdits Store::edits(std::int64_t id) const
{
    Stmt s(m_db, "SELECT frame, keypose FROM edits WHERE clip_id = ?1");
    s.bind(1, id);
    KeyposeEdits e;
    while (s.step())
        e.overrides[s.i32(0)] = s.i32(1) != 0;
    return e;
}

std::map<std::int64_t, KeyposeEdits> Store::allEdits() const
{
    Stmt s(m_db, "SELECT clip_id, frame, keypose FROM edits");
    std::map<std::int64_t, KeyposeEdits> out;
    while (s.step())
        out[s.i64(0)].overrides[s.i32(1)] = s.i32(2) != 0;
    return out;
}

void Store::replaceEdits(std::int64_t id, const KeyposeEdits& edits)
{
    Stmt(m_db, "DELETE FROM edits WHERE clip_id = ?1").bind(1, id).run();
    Stmt ins(m_db, "INSERT INTO edits(clip_id, frame, keypose) VALUES(?1, ?2, ?3)");
    for (const auto& [frame, on] : edits.overrides)
        ins.bind(1, id).bind(2, frame).bind(3, on ? 1 : 0).run();
}

NameValues Store::libraryParams() const
{
    Stmt s(m_db, "SELECT name, value FROM library_params ORDER BY name");
    NameValues out;
    while (s.step())
        out.emplace_back(s.text(0), s.text(1));
    return out;
}

void Store::setLibraryParams(const NameValues& values)
{
    exec("DELETE FROM library_params");
    Stmt ins(m_db, "INSERT OR REPLACE INTO library_params(name, value) VALUES(?1, ?2)");
    for (const auto& [n, v] : values)
        ins.bind(1, n).bind(2, v).run();
}

NameValues Store::clipOverrides(std::int64_t id) const
{
    Stmt s(m_db, "SELECT name, value FROM clip_params WHERE clip_id = ?1 ORDER BY name");
    s.bind(1, id);
    NameValues out;
    while (s.step())
        out.emplace_back(s.text(0), s.text(1));
    return out;
}

void Store::setClipOverrides(std::int64_t id, const NameValues& values)
{
    Stmt(m_db, "DELETE FROM clip_params WHERE clip_id = ?1").bind(1, id).run();
    Stmt ins(m_db, "INSERT OR REPLACE INTO clip_params(clip_id, name, value) VALUES(?1, ?2, ?3)");
    for (const auto& [n, v] : values)
        ins.bind(1, id).bind(2, n).bind(3, v).run();
}

std::map<std::int64_t, CacheEntry> Store::cacheEntries() const
{
    Stmt s(m_db,
        "SELECT clip_id, input_key, frames, fps, joints, layout, automatic, problem "
        "FROM cache.results");
    std::map<std::int64_t, CacheEntry> out;
    while (s.step())
        out[s.i64(0)] = { s.i64(0), s.text(1), s.i32(2), s.f64(3), s.i32(4), s.text(5),
            s.blob<int>(6), s.text(7) };
    return out;
}

void Store::storeResult(
    const CacheEntry& e, const std::vector<std::uint8_t>& analysisBlob, const StoredDescriptors& d)
{
    Stmt(m_db,
        "INSERT OR REPLACE INTO cache.results(clip_id, input_key, frames, fps, joints, "
        "layout, automatic, problem, analysis) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")
        .bind(1, e.clipId)
        .bind(2, e.inputKey)
        .bind(3, e.frames)
        .bind(4, e.fps)
        .bind(5, e.joints)
        .bind(6, e.layout)
        .bindBlob(7, e.automatic.data(), e.automatic.size() * sizeof(int))
        .bind(8, e.problem)
        .bindBlob(9, analysisBlob.data(), analysisBlob.size())
        .run();
    Stmt(m_db, "DELETE FROM cache.descriptors WHERE clip_id = ?1").bind(1, e.clipId).run();
    if (!d.frames.empty())
        Stmt(m_db, "INSERT INTO cache.descriptors(clip_id, frames, vals) VALUES(?1, ?2, ?3)")
            .bind(1, e.clipId)
            .bindBlob(2, d.frames.data(), d.frames.size() * sizeof(int))
            .bindBlob(3, d.values.data(), d.values.size() * sizeof(float))
            .run();
    // Thumbnails of an older analysis may show frames that are no longer keyposes: drop them.
    Stmt(m_db, "DELETE FROM cache.thumbnails WHERE clip_id = ?1").bind(1, e.clipId).run();
}

std::optional<std::vector<std::uint8_t>> Store::analysisBlob(
    std::int64_t id, const std::string& inputKey) const
{
    Stmt s(m_db,
        "SELECT analysis FROM cache.results WHERE clip_id = ?1 AND input_key = ?2 "
        "AND problem = '' AND analysis IS NOT NULL");
    s.bind(1, id).bind(2, inputKey);
    if (!s.step())
        return std::nullopt;
    return s.blob<std::uint8_t>(0);
}

std::vector<StoredDescriptors> Store::descriptors() const
{
    Stmt s(m_db, "SELECT clip_id, frames, vals FROM cache.descriptors");
    std::vector<StoredDescriptors> out;
    while (s.step())
        out.push_back({ s.i64(0), s.blob<int>(1), s.blob<float>(2) });
    return out;
}

void Store::addDescriptors(const StoredDescriptors& d)
{
    std::map<int, const float*> merged;
    std::vector<int> oldFrames;
    std::vector<float> oldValues;
    {
        Stmt s(m_db, "SELECT frames, vals FROM cache.descriptors WHERE clip_id = ?1");
        s.bind(1, d.clipId);
        if (s.step()) {
            oldFrames = s.blob<int>(0);
            oldValues = s.blob<float>(1);
        }
    }
    if (oldValues.size() != oldFrames.size() * kDescriptorSize)
        oldFrames.clear();
    for (size_t i = 0; i < oldFrames.size(); ++i)
        merged[oldFrames[i]] = oldValues.data() + i * kDescriptorSize;
    for (size_t i = 0; i < d.frames.size(); ++i)
        merged[d.frames[i]] = d.values.data() + i * kDescriptorSize;
    std::vector<int> frames;
    std::vector<float> values;
    for (auto [f, v] : merged) {
        frames.push_back(f);
        values.insert(values.end(), v, v + kDescriptorSize);
    }
    Stmt(m_db, "INSERT OR REPLACE INTO cache.descriptors(clip_id, frames, vals) VALUES(?1, ?2, ?3)")
        .bind(1, d.clipId)
        .bindBlob(2, frames.data(), frames.size() * sizeof(int))
        .bindBlob(3, values.data(), values.size() * sizeof(float))
        .run();
}

void Store::dropCache(std::int64_t id)
{
    for (const char* sql : { "DELETE FROM cache.results WHERE clip_id = ?1",
             "DELETE FROM cache.descriptors WHERE clip_id = ?1",
             "DELETE FROM cache.thumbnails WHERE clip_id = ?1" })
        Stmt(m_db, sql).bind(1, id).run();
}

void Store::dropCacheExcept(const std::vector<std::int64_t>& keep)
{
    exec("CREATE TEMP TABLE IF NOT EXISTS keep_ids(id INTEGER PRIMARY KEY); DELETE FROM keep_ids;");
    Stmt ins(m_db, "INSERT OR IGNORE INTO keep_ids(id) VALUES(?1)");
    for (std::int64_t id : keep)
        ins.bind(1, id).run();
    exec("DELETE FROM cache.results WHERE clip_id NOT IN (SELECT id FROM keep_ids);"
         "DELETE FROM cache.descriptors WHERE clip_id NOT IN (SELECT id FROM keep_ids);"
         "DELETE FROM cache.thumbnails WHERE clip_id NOT IN (SELECT id FROM keep_ids);");
}

std::optional<std::vector<unsigned char>> Store::thumbnail(
    std::int64_t id, int frame, int size) const
{
    Stmt s(
        m_db, "SELECT png FROM cache.thumbnails WHERE clip_id = ?1 AND frame = ?2 AND size = ?3");
    s.bind(1, id).bind(2, frame).bind(3, size);
    if (!s.step())
        return std::nullopt;
    return s.blob<unsigned char>(0);
}

void Store::storeThumbnail(
    std::int64_t id, int frame, int size, const std::vector<unsigned char>& png)
{
    Stmt(m_db,
        "INSERT OR REPLACE INTO cache.thumbnails(clip_id, frame, size, png) "
        "VALUES(?1, ?2, ?3, ?4)")
        .bind(1, id)
        .bind(2, frame)
        .bind(3, size)
        .bindBlob(4, png.data(), png.size())
        .run();
}

std::optional<std::string> Store::truthDocument(std::int64_t id) const
{
    Stmt s(m_db, "SELECT document FROM truth WHERE clip_id = ?1");
    s.bind(1, id);
    if (!s.step())
        return std::nullopt;
    return s.text(0);
}

void Store::replaceTruth(std::int64_t id, const std::optional<std::string>& document)
{
    if (!document) {
        Stmt(m_db, "DELETE FROM truth WHERE clip_id = ?1").bind(1, id).run();
        return;
    }
    Stmt(m_db, "INSERT OR REPLACE INTO truth(clip_id, document) VALUES(?1, ?2)")
        .bind(1, id)
        .bind(2, *document)
        .run();
}

} // namespace keypose::library
