#include "core/library/store.h"

#include "core/library/library.h"
#include "core/library/pose_descriptor.h"

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sqlite3.h>
#include <sys/file.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>
#include <thread>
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

// Version 4: each override's time of change (per-frame last writer wins, docs/library.md), a
// `generation` counter bumped by triggers on every user table (Library::userDataStamp: one
// indexed read tells a window that another connection or process changed user data), the
// application id and a `format` meta row that tell a Keypose library from any other SQLite file.
constexpr const char* kMigrateV3toV4 = R"sql(
ALTER TABLE edits ADD COLUMN changed_at INTEGER NOT NULL DEFAULT 0;
CREATE TABLE generation(id INTEGER PRIMARY KEY CHECK(id = 1), value INTEGER NOT NULL);
INSERT INTO generation(id, value) VALUES(1, 0);
CREATE TRIGGER edits_insert AFTER INSERT ON edits BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER edits_update AFTER UPDATE ON edits BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER edits_delete AFTER DELETE ON edits BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER truth_insert AFTER INSERT ON truth BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER truth_update AFTER UPDATE ON truth BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER truth_delete AFTER DELETE ON truth BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clips_insert AFTER INSERT ON clips BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clips_update AFTER UPDATE ON clips BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clips_delete AFTER DELETE ON clips BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER library_params_insert AFTER INSERT ON library_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER library_params_update AFTER UPDATE ON library_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER library_params_delete AFTER DELETE ON library_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clip_params_insert AFTER INSERT ON clip_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clip_params_update AFTER UPDATE ON clip_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clip_params_delete AFTER DELETE ON clip_params
  BEGIN UPDATE generation SET value = value + 1; END;
INSERT OR REPLACE INTO meta(key, value) VALUES('format', 'keypose-library');
PRAGMA application_id = 1263555397;
PRAGMA user_version = 4;
)sql";
static_assert(Store::kLibraryApplicationId == 1263555397);

// Version 5 (issue 17): curating. A rating and a colour label are columns of the clip, beside
// its note (each change one UPDATE of that column: a rating and a label set at once by two
// writers both land); tags are one row each, unique per clip without regard to ASCII case.
// The clips triggers already bump `generation` for the columns; `tags` gets its own. The values
// are checked by triggers rather than CHECK constraints: quick_check, run at every open,
// evaluates CHECKs on every row (2,500 clips: quick_check 0.5 → 2.1 ms), never triggers.
constexpr const char* kMigrateV4toV5 = R"sql(
ALTER TABLE clips ADD COLUMN rating INTEGER NOT NULL DEFAULT 0;
ALTER TABLE clips ADD COLUMN label TEXT NOT NULL DEFAULT 'none';
CREATE TRIGGER clips_curation_insert BEFORE INSERT ON clips
  WHEN NEW.rating NOT BETWEEN 0 AND 5
    OR NEW.label NOT IN ('none', 'red', 'yellow', 'green', 'blue', 'purple')
  BEGIN SELECT RAISE(ABORT, 'a rating is 0 to 5; a label none, red, yellow, green, blue, purple');
  END;
CREATE TRIGGER clips_curation_update BEFORE UPDATE OF rating, label ON clips
  WHEN NEW.rating NOT BETWEEN 0 AND 5
    OR NEW.label NOT IN ('none', 'red', 'yellow', 'green', 'blue', 'purple')
  BEGIN SELECT RAISE(ABORT, 'a rating is 0 to 5; a label none, red, yellow, green, blue, purple');
  END;
CREATE TABLE tags(
  clip_id INTEGER NOT NULL REFERENCES clips(id) ON DELETE CASCADE,
  tag TEXT NOT NULL COLLATE NOCASE,
  PRIMARY KEY(clip_id, tag));
CREATE INDEX tags_tag ON tags(tag);
CREATE TRIGGER tags_insert AFTER INSERT ON tags
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER tags_update AFTER UPDATE ON tags
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER tags_delete AFTER DELETE ON tags
  BEGIN UPDATE generation SET value = value + 1; END;
PRAGMA user_version = 5;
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

// An error of SQLite with its primary result code (SQLITE_BUSY, SQLITE_CORRUPT, …).
class SqliteError : public LibraryError {
public:
    SqliteError(const std::string& what, int code)
        : LibraryError(what)
        , code(code)
    {
    }
    int code;
};

[[noreturn]] void fail(sqlite3* db, const std::string& what)
{
    throw SqliteError(what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"),
        db ? sqlite3_extended_errcode(db) & 0xff : SQLITE_NOMEM);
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
    if (const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err); rc != SQLITE_OK) {
        const std::string msg = err ? err : sqlite3_errstr(rc);
        sqlite3_free(err);
        throw SqliteError(msg, rc & 0xff);
    }
}

bool isBusy(int code)
{
    return code == SQLITE_BUSY || code == SQLITE_LOCKED;
}

bool isCorrupt(int code)
{
    return code == SQLITE_CORRUPT || code == SQLITE_NOTADB;
}

// 30 s, so that the app and the CLI on one library wait for each other rather than fail;
// KEYPOSE_BUSY_TIMEOUT_MS overrides it (tests of the busy path).
int busyTimeoutMs()
{
    if (const char* env = std::getenv("KEYPOSE_BUSY_TIMEOUT_MS"); env && *env)
        return std::max(0, std::atoi(env));
    return 30000;
}

// Runs `step`; SQLITE_BUSY / SQLITE_LOCKED (some are returned without waiting, e.g. while
// another process recovers or checkpoints the WAL) is retried a few times within the busy
// timeout. Still busy: the SqliteError is rethrown, and the caller says "busy", never "damaged".
template <class F> void retryBusy(F&& step)
{
    const auto start = std::chrono::steady_clock::now();
    for (int attempt = 1;; ++attempt) {
        try {
            step();
            return;
        } catch (const SqliteError& e) {
            const auto waited = std::chrono::steady_clock::now() - start;
            if (!isBusy(e.code) || attempt >= 5 || waited > std::chrono::milliseconds(busyTimeoutMs()))
                throw;
            std::this_thread::sleep_for(std::chrono::milliseconds(20 * attempt));
        }
    }
}

// Every connection: WAL (readers never block the writer) and synchronous=NORMAL.
void configure(sqlite3* db, const char* schema)
{
    const std::string s = schema;
    execOn(db, ("PRAGMA " + s + ".journal_mode=WAL; PRAGMA " + s + ".synchronous=NORMAL;").c_str());
}

std::int64_t pragmaInt(sqlite3* db, const std::string& pragma)
{
    Stmt s(db, ("PRAGMA " + pragma).c_str());
    return s.step() ? s.i64(0) : 0;
}

// The tables of the schema `schema` among `names`.
int tablesPresent(sqlite3* db, const std::string& schema, const std::vector<std::string>& names)
{
    Stmt s(db, ("SELECT name FROM " + schema + ".sqlite_master WHERE type = 'table'").c_str());
    int n = 0;
    while (s.step())
        n += std::count(names.begin(), names.end(), s.text(0)) > 0;
    return n;
}

std::string hexId(std::int64_t id)
{
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08x", static_cast<unsigned>(id));
    return buf;
}

// "ok" from PRAGMA quick_check, else its first problem. An error that stops it (corrupt, busy,
// I/O) is thrown as SqliteError: the caller tells busy from damage by its code.
std::string quickCheck(sqlite3* db, const char* schema)
{
    Stmt s(db, (std::string("PRAGMA ") + schema + ".quick_check").c_str());
    return s.step() ? s.text(0) : "no result";
}

void removeDbFiles(const std::string& path)
{
    std::error_code ec;
    for (const char* suffix : { "", "-wal", "-shm", "-journal" })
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

// rename() that never replaces: false with errno EEXIST when `to` exists. Filesystems without
// RENAME_NOREPLACE get link() + unlink(), which refuses an existing name the same way.
bool moveNoReplace(const std::string& from, const std::string& to)
{
    if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0)
        return true;
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
        return false;
    if (::link(from.c_str(), to.c_str()) != 0)
        return false;
    ::unlink(from.c_str());
    return true;
}

// Moves `path` (and its -wal and -shm) to `path.<what>-<UTC time>-<pid>-<n>`, a name no other
// file has: two set-asides in one second (or by two processes) never replace each other.
std::string setAside(const std::string& path, const std::string& what)
{
    const std::string stem = path + "." + what + "-" + timestamp() + "-" + std::to_string(::getpid());
    for (int n = 1; n < 10000; ++n) {
        const std::string aside = stem + "-" + std::to_string(n);
        std::error_code ec;
        if (fs::exists(fs::symlink_status(aside + "-wal", ec))
            || fs::exists(fs::symlink_status(aside + "-shm", ec)))
            continue;
        if (!moveNoReplace(path, aside)) {
            if (errno == EEXIST)
                continue;
            throw LibraryError(path + ": error: cannot move it aside to " + aside + ": "
                + std::strerror(errno));
        }
        for (const char* suffix : { "-wal", "-shm" })
            if (fs::exists(fs::symlink_status(path + suffix, ec)))
                moveNoReplace(path + suffix, aside + suffix);
        return aside;
    }
    throw LibraryError(path + ": error: cannot find a free name to move it aside");
}

void logLine(const std::string& line)
{
    std::fprintf(stderr, "keypose: %s\n", line.c_str());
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

const char* Store::libraryMigrationV2toV3()
{
    return kMigrateV2toV3;
}

const char* Store::libraryMigrationV3toV4()
{
    return kMigrateV3toV4;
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

Store::Store(const std::string& dbDir, CacheCheck cacheCheck)
{
    const OpenLock lock(dbDir);
    m_libraryPath = (fs::path(dbDir) / "library.db").string();
    m_cachePath = (fs::path(dbDir) / "cache.db").string();
    openLibrary(m_libraryPath);
    try {
        openCache(m_cachePath, cacheCheck == CacheCheck::Full);
    } catch (const SqliteError& e) {
        sqlite3_close_v2(m_db);
        if (isBusy(e.code))
            throw LibraryError(m_cachePath + ": error: the library is busy (another Keypose is "
                                             "writing); try again");
        throw LibraryError(m_cachePath + ": error: " + e.what());
    } catch (...) {
        sqlite3_close_v2(m_db);
        throw;
    }
}

Store::~Store()
{
    sqlite3_close_v2(m_db);
}

// A new library.db is built whole in a temporary file beside it (schema, application id, meta)
// and moved into place only if no library.db exists meanwhile: a disk full or a kill during
// creation leaves no half-made library.db, only a temporary file that the next creation
// replaces.
void Store::createLibrary(const std::string& path, bool replaceEmpty)
{
    // Under the open lock nobody else is creating: any earlier temporary file is a leftover.
    std::error_code ec;
    const std::string prefix = fs::path(path).filename().string() + ".new-";
    for (const auto& f : fs::directory_iterator(fs::path(path).parent_path(), ec))
        if (f.path().filename().string().rfind(prefix, 0) == 0)
            fs::remove(f.path(), ec);
    const std::string tmp = path + ".new-" + std::to_string(::getpid());
    removeDbFiles(tmp);
    sqlite3* db = nullptr;
    std::string problem;
    if (sqlite3_open_v2(tmp.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr)
        != SQLITE_OK) {
        problem = db ? sqlite3_errmsg(db) : "out of memory";
    } else {
        try {
            execOn(db, "BEGIN IMMEDIATE");
            execOn(db, kLibraryV1);
            execOn(db, kMigrateV1toV2);
            execOn(db, kMigrateV2toV3);
            execOn(db, kMigrateV3toV4);
            execOn(db, kMigrateV4toV5);
            execOn(db, "COMMIT"); // rollback journal, synchronous=FULL: on disk when it returns
        } catch (const LibraryError& e) {
            problem = e.what();
        }
    }
    if (problem.empty() && sqlite3_close(db) != SQLITE_OK)
        problem = sqlite3_errmsg(db);
    else if (!problem.empty())
        sqlite3_close_v2(db);
    if (!problem.empty()) {
        removeDbFiles(tmp);
        throw LibraryError(path + ": error: cannot create the library database: " + problem);
    }
    bool moved;
    if (replaceEmpty) {
        // The empty file of an interrupted creation (older versions made library.db first).
        moved = fs::file_size(path, ec) == 0 && !ec && ::rename(tmp.c_str(), path.c_str()) == 0;
    } else {
        moved = moveNoReplace(tmp, path);
        if (!moved && errno != EEXIST) {
            const std::string why = std::strerror(errno);
            removeDbFiles(tmp);
            throw LibraryError(path + ": error: cannot create the library database: " + why);
        }
    }
    removeDbFiles(tmp); // not moved: another process made library.db meanwhile; theirs is used
    if (moved) {
        const int dir = ::open(fs::path(path).parent_path().c_str(), O_RDONLY | O_DIRECTORY);
        if (dir >= 0) {
            ::fsync(dir); // the new name survives a power cut too
            ::close(dir);
        }
    }
}

// Id 0 with our tables: a Keypose library from before schema 4 (stamped by the migration).
// Id 0 and no table at all, version 0: an empty database an older version began to make.
bool Store::isOurLibrary(std::int64_t applicationId)
{
    if (applicationId == kLibraryApplicationId)
        return true;
    if (applicationId != 0)
        return false;
    if (tablesPresent(m_db, "main", { "meta", "clips" }) == 2)
        return true;
    Stmt t(m_db, "SELECT count(*) FROM main.sqlite_master");
    return t.step() && t.i64(0) == 0 && pragmaInt(m_db, "main.user_version") == 0;
}

// library.db is what the user owns. Only a real corruption verdict (SQLITE_CORRUPT,
// SQLITE_NOTADB, quick_check rows that are not "ok") sets it aside; busy or locked is never
// damage (the busy timeout is set first, then retried, then "busy" is the error); a foreign
// SQLite file is refused before anything is written to it.
void Store::openLibrary(const std::string& path)
{
    struct stat st { };
    const bool exists = ::lstat(path.c_str(), &st) == 0;
    if (exists && !S_ISREG(st.st_mode))
        throw LibraryError(path + ": error: the library database is not a regular file; move it "
                                  "away (nothing was changed)");
    // A 0-byte library.db with no WAL holds nothing: the creation by an older version was
    // interrupted (disk full, kill) before its first write. Made anew rather than called damage.
    std::error_code ec;
    bool replaceEmpty = false;
    if (exists && st.st_size == 0 && !(fs::file_size(path + "-wal", ec) > 0 && !ec)) {
        logLine(path + ": empty (a creation that never finished): a new library is made");
        replaceEmpty = true;
    }
    if (!exists || replaceEmpty)
        createLibrary(path, replaceEmpty);
    if (sqlite3_open_v2(path.c_str(), &m_db,
            SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX, nullptr)
        != SQLITE_OK) {
        const std::string msg = m_db ? sqlite3_errmsg(m_db) : "out of memory";
        sqlite3_close_v2(m_db);
        m_db = nullptr;
        throw LibraryError(path + ": error: cannot open the library database: " + msg);
    }
    sqlite3_busy_timeout(m_db, busyTimeoutMs()); // before anything reads the file
    std::string problem;
    try {
        // Ours? Read-only questions first: a foreign file is left exactly as it was.
        retryBusy([&] {
            const std::int64_t app = pragmaInt(m_db, "main.application_id");
            if (!isOurLibrary(app))
                throw LibraryError("is not a Keypose library (application id " + hexId(app)
                    + (app == 0 ? ", no Keypose tables" : "")
                    + "); nothing was changed: use another --db folder");
        });
        retryBusy([&] {
            const std::string check = quickCheck(m_db, "main");
            if (check != "ok")
                problem = check;
        });
        if (problem.empty()) {
            retryBusy([&] {
                configure(m_db, "main");
                execOn(m_db, "PRAGMA foreign_keys=ON");
            });
            retryBusy([&] { migrate(); });
        }
    } catch (const SqliteError& e) {
        sqlite3_close_v2(m_db);
        m_db = nullptr;
        if (isBusy(e.code))
            throw LibraryError(path + ": error: the library is busy (another Keypose is writing); "
                                      "try again");
        if (!isCorrupt(e.code))
            throw LibraryError(path + ": error: " + e.what());
        problem = e.what();
    } catch (const LibraryError& e) {
        sqlite3_close_v2(m_db);
        m_db = nullptr;
        throw LibraryError(path + ": error: " + e.what());
    }
    if (!problem.empty()) {
        // Kept aside, never replaced silently: the user decides what to do with it.
        sqlite3_close_v2(m_db);
        m_db = nullptr;
        const std::string aside = setAside(path, "damaged");
        throw LibraryError(path + ": error: the library database is damaged (" + problem
            + "); it was moved to " + aside
            + " and a new, empty library will be made on the next open");
    }
}

void Store::migrate()
{
    const int version = static_cast<int>(pragmaInt(m_db, "main.user_version"));
    if (version > kLibraryVersion)
        throw LibraryError("made by a newer Keypose (schema " + std::to_string(version)
            + ", this one reads up to " + std::to_string(kLibraryVersion) + ")");
    if (version == kLibraryVersion)
        return;
    execOn(m_db, "BEGIN IMMEDIATE");
    try {
        // Re-read under the write lock: another process may have migrated meanwhile.
        const int now = static_cast<int>(pragmaInt(m_db, "main.user_version"));
        if (now == 0)
            execOn(m_db, kLibraryV1);
        if (now <= 1)
            execOn(m_db, kMigrateV1toV2);
        if (now <= 2)
            execOn(m_db, kMigrateV2toV3);
        if (now <= 3)
            execOn(m_db, kMigrateV3toV4);
        if (now <= 4)
            execOn(m_db, kMigrateV4toV5);
        execOn(m_db, "COMMIT");
    } catch (...) {
        sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
    }
}

namespace {
// cache.db's identity, size and time ("" while its WAL holds pages: the file is about to
// change): a full check that passed for this stamp need not be repeated.
std::string fileStamp(const std::string& path)
{
    struct stat st { }, wal { };
    if (::stat(path.c_str(), &st) != 0
        || (::stat((path + "-wal").c_str(), &wal) == 0 && wal.st_size > 0))
        return "";
    return std::to_string(st.st_ino) + " " + std::to_string(st.st_size) + " "
        + std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec);
}

std::string checkedStamp(const std::string& path)
{
    std::ifstream in(path + ".checked");
    std::string line;
    std::getline(in, line);
    return line;
}

// `cache.db.checked`: the stamp of the file when quick_check last passed (temp + rename).
void recordChecked(const std::string& path)
{
    const std::string stamp = fileStamp(path);
    if (stamp.empty())
        return;
    const std::string tmp = path + ".checked.tmp-" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << stamp << "\n";
        if (!out)
            return; // only an optimisation: the next index checks again
    }
    if (::rename(tmp.c_str(), (path + ".checked").c_str()) != 0)
        ::unlink(tmp.c_str());
}

// What a cache.db on disk is, asked on a connection of its own.
enum class CacheState { Ours, Foreign, Broken };

CacheState inspectCache(const std::string& path, bool fullCheck)
{
    sqlite3* c = nullptr;
    CacheState state = CacheState::Broken;
    if (sqlite3_open_v2(path.c_str(), &c, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
        sqlite3_busy_timeout(c, busyTimeoutMs());
        try {
            retryBusy([&] {
                state = CacheState::Broken;
                const std::int64_t app = pragmaInt(c, "main.application_id");
                const int ours
                    = tablesPresent(c, "main", { "results", "descriptors", "thumbnails" });
                if (app != Store::kCacheApplicationId && !(app == 0 && ours == 3)) {
                    // Another program's database is never written into: set aside.
                    Stmt t(c, "SELECT count(*) FROM main.sqlite_master");
                    if (t.step() && t.i64(0) > 0)
                        state = CacheState::Foreign;
                    return;
                }
                if (ours != 3 || pragmaInt(c, "main.user_version") != Store::kCacheVersion)
                    return; // another version: rebuilt
                // A truncated file has fewer bytes than its header's page count says (with no
                // WAL that could hold the rest).
                std::error_code ec;
                if (!fs::exists(path + "-wal", ec)
                    && pragmaInt(c, "main.page_count") * pragmaInt(c, "main.page_size")
                        > static_cast<std::int64_t>(fs::file_size(path, ec)))
                    return;
                // Reads every page (~60 MB for 2,500 clips): only in the index, and only when the
                // file changed since the last check that passed (checkedStamp).
                if (fullCheck && checkedStamp(path) != fileStamp(path)) {
                    if (quickCheck(c, "main") != "ok")
                        return;
                    recordChecked(path);
                }
                state = CacheState::Ours;
            });
        } catch (const SqliteError& e) {
            // Still busy: another process is using it, so it is not this one's to remove.
            if (isBusy(e.code))
                state = CacheState::Ours;
        } catch (const LibraryError&) {
        }
    }
    sqlite3_close_v2(c);
    return state;
}
} // namespace

// cache.db is disposable: whatever is wrong with it (damaged, another version, a foreign file,
// not a regular file) it is set aside or removed and made again, with one line on stderr;
// library.db is never touched here. A cache.db that cannot even be moved: a private temporary
// cache for this process, so that no command fails because of it.
void Store::openCache(const std::string& path, bool fullCheck)
{
    struct stat st { };
    bool fresh = true;
    if (::lstat(path.c_str(), &st) == 0) {
        if (!S_ISREG(st.st_mode)) {
            try {
                logLine(path + ": not a regular file: moved to " + setAside(path, "unusable")
                    + "; a new cache is made");
            } catch (const LibraryError& e) {
                logLine(std::string(e.what()) + "; a temporary cache is used");
                attachCache("");
                execOn(m_db, kCacheDdl);
                return;
            }
        } else if (st.st_size == 0 && !fs::exists(path + "-wal")) {
            removeDbFiles(path);
        } else {
            switch (inspectCache(path, fullCheck)) {
            case CacheState::Ours:
                fresh = false;
                break;
            case CacheState::Foreign:
                logLine(path + ": not a Keypose cache: moved to " + setAside(path, "foreign")
                    + "; a new cache is made");
                break;
            case CacheState::Broken:
                logLine(path
                    + ": damaged or of another version: rebuilt (the next index analyses "
                      "again)");
                removeDbFiles(path);
                break;
            }
        }
    }
    attachCache(path);
    if (fresh) {
        execOn(m_db, "BEGIN IMMEDIATE");
        try {
            if (pragmaInt(m_db, "cache.user_version") == 0) {
                execOn(m_db, kCacheDdl);
                execOn(m_db, "PRAGMA cache.application_id = 1263555395");
            }
            execOn(m_db, "COMMIT");
        } catch (...) {
            sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
            throw;
        }
    }
}

// library.db is opened without SQLITE_OPEN_CREATE (never made by accident), and ATTACH takes
// the connection's flags: a missing cache.db is created by a connection of its own first.
void createEmptyDatabase(const std::string& path)
{
    sqlite3* c = nullptr;
    sqlite3_open_v2(path.c_str(), &c, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
    sqlite3_close_v2(c);
}

void Store::attachCache(const std::string& path)
{
    Stmt attach(m_db, "ATTACH DATABASE ?1 AS cache");
    if (!path.empty() && !fs::exists(path))
        createEmptyDatabase(path);
    attach.bind(1, path).run();
    if (!path.empty())
        retryBusy([&] { configure(m_db, "cache"); });
    struct stat st { };
    m_cacheInode = !path.empty() && ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

bool Store::cacheDamaged(const std::exception& error) const
{
    const auto* e = dynamic_cast<const SqliteError*>(&error);
    if (!e || !isCorrupt(e->code))
        return false;
    try {
        return quickCheck(m_db, "cache") != "ok";
    } catch (const SqliteError& again) {
        return isCorrupt(again.code);
    }
}

void Store::rebuildCache(const std::string& why)
{
    sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr); // none open: a harmless error
    execOn(m_db, "DETACH DATABASE cache");
    const OpenLock lock(fs::path(m_cachePath).parent_path().string());
    struct stat st { };
    // Still the file found damaged (not another process's new one): removed.
    if (::stat(m_cachePath.c_str(), &st) == 0 && st.st_ino == m_cacheInode) {
        logLine(m_cachePath + ": damaged (" + why + "): rebuilt (the next index analyses again)");
        removeDbFiles(m_cachePath);
    }
    openCache(m_cachePath, true);
}

void Store::exec(const char* sql)
{
    execOn(m_db, sql);
}

Store::Transaction::Transaction(Store& store)
    : m_store(store)
{
    // A library.db this user may read but not write (another user's library, --db on it):
    // SQLite opened it read-only; said before anything is tried.
    if (sqlite3_db_readonly(store.m_db, "main") == 1)
        throw LibraryError(store.m_libraryPath + ": error: the library database is read-only "
            "for this user; nothing was changed");
    store.exec("BEGIN IMMEDIATE");
    m_generation = store.generation();
}

Store::Transaction::~Transaction()
{
    if (!m_done)
        sqlite3_exec(m_store.m_db, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Store::Transaction::commit()
{
    const std::int64_t added = m_store.generation() - m_generation;
    m_store.exec("COMMIT");
    m_done = true;
    m_store.m_ownChanges += added;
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
    = "SELECT id, rel_path, format, size, mtime_ns, content_hash, missing, note, rating, label "
      "FROM clips";

StoredClip readClip(const Stmt& s)
{
    return { s.i64(0), s.text(1), s.text(2), s.i64(3), s.i64(4), s.text(5), s.i32(6) != 0,
        s.text(7), s.i32(8), s.text(9) };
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

void Store::setRating(std::int64_t id, int rating)
{
    Stmt(m_db, "UPDATE clips SET rating = ?2 WHERE id = ?1").bind(1, id).bind(2, rating).run();
}

void Store::setLabel(std::int64_t id, const std::string& label)
{
    Stmt(m_db, "UPDATE clips SET label = ?2 WHERE id = ?1").bind(1, id).bind(2, label).run();
}

bool Store::addTag(std::int64_t id, const std::string& tag)
{
    Stmt(m_db, "INSERT OR IGNORE INTO tags(clip_id, tag) VALUES(?1, ?2)")
        .bind(1, id)
        .bind(2, tag)
        .run();
    return sqlite3_changes(m_db) > 0;
}

bool Store::removeTag(std::int64_t id, const std::string& tag)
{
    Stmt(m_db, "DELETE FROM tags WHERE clip_id = ?1 AND tag = ?2").bind(1, id).bind(2, tag).run();
    return sqlite3_changes(m_db) > 0;
}

std::vector<std::string> Store::tags(std::int64_t id) const
{
    Stmt s(m_db, "SELECT tag FROM tags WHERE clip_id = ?1 ORDER BY tag");
    s.bind(1, id);
    std::vector<std::string> out;
    while (s.step())
        out.push_back(s.text(0));
    return out;
}

std::map<std::int64_t, std::vector<std::string>> Store::allTags() const
{
    Stmt s(m_db, "SELECT clip_id, tag FROM tags ORDER BY clip_id, tag");
    std::map<std::int64_t, std::vector<std::string>> out;
    while (s.step())
        out[s.i64(0)].push_back(s.text(1));
    return out;
}

std::vector<std::int64_t> Store::clipsWithTruth() const
{
    Stmt s(m_db, "SELECT clip_id FROM truth ORDER BY clip_id");
    std::vector<std::int64_t> out;
    while (s.step())
        out.push_back(s.i64(0));
    return out;
}

bool Store::hasTruth(std::int64_t id) const
{
    Stmt s(m_db, "SELECT 1 FROM truth WHERE clip_id = ?1");
    s.bind(1, id);
    return s.step();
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
    const std::int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::system_clock::now().time_since_epoch())
                                 .count();
    Stmt(m_db, "DELETE FROM edits WHERE clip_id = ?1").bind(1, id).run();
    Stmt ins(m_db, "INSERT INTO edits(clip_id, frame, keypose, changed_at) VALUES(?1, ?2, ?3, ?4)");
    for (const auto& [frame, on] : edits.overrides)
        ins.bind(1, id).bind(2, frame).bind(3, on ? 1 : 0).bind(4, now).run();
}

void Store::setOverride(
    std::int64_t id, int frame, std::optional<bool> keypose, std::int64_t changedAtMs)
{
    if (!keypose) {
        Stmt(m_db, "DELETE FROM edits WHERE clip_id = ?1 AND frame = ?2")
            .bind(1, id)
            .bind(2, frame)
            .run();
        return;
    }
    Stmt(m_db,
        "INSERT INTO edits(clip_id, frame, keypose, changed_at) VALUES(?1, ?2, ?3, ?4) "
        "ON CONFLICT(clip_id, frame) DO UPDATE SET keypose = excluded.keypose, "
        "changed_at = excluded.changed_at")
        .bind(1, id)
        .bind(2, frame)
        .bind(3, *keypose ? 1 : 0)
        .bind(4, changedAtMs)
        .run();
}

void Store::clearEdits(std::int64_t id)
{
    Stmt(m_db, "DELETE FROM edits WHERE clip_id = ?1").bind(1, id).run();
}

std::int64_t Store::generation() const
{
    Stmt s(m_db, "SELECT value FROM generation WHERE id = 1");
    return s.step() ? s.i64(0) : 0;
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

void Store::setLibraryParam(const std::string& name, const std::string& value)
{
    Stmt(m_db, "INSERT OR REPLACE INTO library_params(name, value) VALUES(?1, ?2)")
        .bind(1, name)
        .bind(2, value)
        .run();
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

void Store::setClipParam(
    std::int64_t id, const std::string& name, const std::optional<std::string>& value)
{
    if (!value) {
        Stmt(m_db, "DELETE FROM clip_params WHERE clip_id = ?1 AND name = ?2")
            .bind(1, id)
            .bind(2, name)
            .run();
        return;
    }
    Stmt(m_db, "INSERT OR REPLACE INTO clip_params(clip_id, name, value) VALUES(?1, ?2, ?3)")
        .bind(1, id)
        .bind(2, name)
        .bind(3, *value)
        .run();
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
