#include "core/library/location.h"

#include "core/clipdata/per_user.h"

#include "core/library/library_error.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace keypose::library {

bool under(const std::string& path, const std::string& root)
{
    return path == root
        || (path.size() > root.size() && path.compare(0, root.size(), root) == 0
            && (root.back() == '/' || path[root.size()] == '/'));
}

std::string canonicalOr(const std::string& path)
{
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(path, ec);
    return ec ? fs::absolute(path).lexically_normal().string() : c.string();
}

bool insideRoot(const std::string& root, const std::string& rel, bool resolveLinks)
{
    if (rel.empty() || rel.find('\0') != std::string::npos)
        return false;
    const fs::path r(rel);
    if (r.is_absolute() || r.has_root_name() || r.has_root_directory())
        return false;
    for (const fs::path& part : r)
        if (part == "..")
            return false;
    if (!resolveLinks)
        return true;
    return under(canonicalOr((fs::path(root) / r).string()), canonicalOr(root));
}

Location locate(const std::string& root, const std::string& dbDirOverride)
{
    Location loc;
    std::error_code ec;
    fs::path abs = fs::weakly_canonical(fs::absolute(root), ec);
    if (ec)
        abs = fs::absolute(root);
    loc.root = abs.string();
    if (!dbDirOverride.empty()) {
        loc.dbDir = fs::absolute(dbDirOverride).lexically_normal().string();
        return loc;
    }
    const fs::path local = abs / ".keypose";
    const bool localOk = fs::is_directory(local, ec) ? ::access(local.c_str(), W_OK | X_OK) == 0
                                                     : ::access(abs.c_str(), W_OK | X_OK) == 0;
    if (localOk) {
        loc.dbDir = local.string();
        return loc;
    }
    loc.fallback = true;
    // The one per-user scheme (core/clipdata/per_user): a read-only library's databases under
    // <base>/keypose/libraries/<XXH3-64 of the root>. In /tmp anyone can create a name first:
    // Library::open makes privateBase 0700 and checks it.
    const PerUserBase base = perUserBase();
    loc.privateBase = base.privateBase;
    loc.dbDir = (fs::path(base.folder) / "libraries" / xxh3Hex(loc.root)).string();
    return loc;
}

namespace {

// The per-user folder in /tmp: made with mode 0700 if absent, then accepted only if it is a
// folder (not a link) owned by this user with mode 0700 — else another user could read or
// replace the databases (issue 14).
void ensurePrivateFolder(const std::string& dir)
{
    if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
        throw LibraryError(
            dir + ": error: cannot create the per-user folder: " + std::strerror(errno));
    struct stat st { };
    if (::lstat(dir.c_str(), &st) != 0)
        throw LibraryError(
            dir + ": error: cannot check the per-user folder: " + std::strerror(errno));
    std::string why;
    if (!S_ISDIR(st.st_mode))
        why = S_ISLNK(st.st_mode) ? "it is a symlink" : "it is not a folder";
    else if (st.st_uid != ::getuid())
        why = "it belongs to user " + std::to_string(st.st_uid) + ", not to you ("
            + std::to_string(::getuid()) + ")";
    else if ((st.st_mode & 07777) != 0700)
        why = "its mode is " + [&] {
            char m[8];
            std::snprintf(m, sizeof m, "%04o", static_cast<unsigned>(st.st_mode & 07777));
            return std::string(m);
        }() + ", not 0700";
    if (!why.empty())
        throw LibraryError(dir + ": error: refusing the per-user folder: " + why
            + "; another user may have made it (remove it, or set HOME or XDG_DATA_HOME)");
}

// A planted symlink in the database folder would make SQLite and the lock write wherever it
// points: refuse the folder (when it is the library's .keypose) and each of its files that is
// a link.
void refuseLinks(const Location& loc, bool defaultFolder)
{
    struct stat st { };
    if (defaultFolder && ::lstat(loc.dbDir.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
        throw LibraryError(loc.dbDir
            + ": error: refusing a .keypose folder that is a symlink "
              "(it would put the library's databases wherever it points); remove the link");
    for (const char* name : { "library.db", "library.db-wal", "library.db-shm",
             "library.db-journal", "cache.db", "cache.db-wal", "cache.db-shm", "cache.db-journal",
             "open.lock", "role_mappings.json" }) {
        const std::string path = (fs::path(loc.dbDir) / name).string();
        if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
            throw LibraryError(path
                + ": error: refusing a database file that is a symlink (it "
                  "would be written wherever it points); remove the link");
    }
}

} // namespace

void prepareDatabaseFolder(const Location& loc, bool defaultFolder)
{
    if (!loc.privateBase.empty())
        ensurePrivateFolder(loc.privateBase);
    refuseLinks(loc, defaultFolder);
    std::error_code ec;
    fs::create_directories(loc.dbDir, ec);
    // A folder that is there but not writable (another user's library): said so, since every
    // command, even `list`, writes (WAL, the open lock).
    if (!ec && ::access(loc.dbDir.c_str(), W_OK | X_OK) != 0) {
        const int why = errno;
        if (fs::is_directory(loc.dbDir, ec))
            throw LibraryError(loc.dbDir + ": error: the library's database folder is read-only "
                "for this user (" + std::strerror(why) + "); nothing was changed");
    }
    if (ec || ::access(loc.dbDir.c_str(), W_OK | X_OK) != 0)
        throw LibraryError(loc.dbDir + ": error: cannot create the library's database folder"
            + (ec ? ": " + ec.message() : std::string()));
    refuseLinks(loc, defaultFolder); // again: the folder may have been made by now
}

} // namespace keypose::library
