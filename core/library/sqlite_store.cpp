// Opening, creating, migrating and repairing the two SQLite files, and write transactions.
#include "core/library/sqlite_store.h"

#include "core/library/sqlite_detail.h"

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
using namespace sqlite_impl;
namespace {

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

SqliteStore::SqliteStore(const std::string& dbDir, CacheCheck cacheCheck)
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

SqliteStore::~SqliteStore()
{
    sqlite3_close_v2(m_db);
}

// A new library.db is built whole in a temporary file beside it (schema, application id, meta)
// and moved into place only if no library.db exists meanwhile: a disk full or a kill during
// creation leaves no half-made library.db, only a temporary file that the next creation
// replaces.
void SqliteStore::createLibrary(const std::string& path, bool replaceEmpty)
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
bool SqliteStore::isOurLibrary(std::int64_t applicationId)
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
void SqliteStore::openLibrary(const std::string& path)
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

void SqliteStore::migrate()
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
                if (app != SqliteStore::kCacheApplicationId && !(app == 0 && ours == 3)) {
                    // Another program's database is never written into: set aside.
                    Stmt t(c, "SELECT count(*) FROM main.sqlite_master");
                    if (t.step() && t.i64(0) > 0)
                        state = CacheState::Foreign;
                    return;
                }
                if (ours != 3 || pragmaInt(c, "main.user_version") != SqliteStore::kCacheVersion)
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
void SqliteStore::openCache(const std::string& path, bool fullCheck)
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

void SqliteStore::attachCache(const std::string& path)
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

bool SqliteStore::cacheDamaged(const std::exception& error) const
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

void SqliteStore::rebuildCache(const std::string& why)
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

void SqliteStore::exec(const char* sql)
{
    execOn(m_db, sql);
}

void SqliteStore::beginWrite()
{
    // A library.db this user may read but not write (another user's library, --db on it):
    // SQLite opened it read-only; said before anything is tried.
    if (sqlite3_db_readonly(m_db, "main") == 1)
        throw LibraryError(m_libraryPath + ": error: the library database is read-only "
            "for this user; nothing was changed");
    exec("BEGIN IMMEDIATE");
    m_writeGeneration = generation();
}

void SqliteStore::rollbackWrite() noexcept
{
    sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
}

void SqliteStore::commitWrite()
{
    const std::int64_t added = generation() - m_writeGeneration;
    exec("COMMIT");
    m_ownChanges += added;
}

} // namespace keypose::library
