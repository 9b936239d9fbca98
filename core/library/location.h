// Where a library's databases live (docs/library.md "Where the databases live"): the library's
// own .keypose folder, else the one per-user fallback folder; and the checks every path made
// from database content goes through. Qt-free.
#pragma once

#include <string>

namespace keypose::library {

// Where a library's two databases live: <root>/.keypose/ when writable, else a per-user data
// folder keyed by the root's absolute path; `dbDir` overrides.
struct Location {
    std::string root; // absolute library folder
    std::string dbDir; // folder holding library.db (user data) and cache.db (disposable)
    bool fallback = false; // true when the root was not writable
    // With no XDG_DATA_HOME, HOME or XDG_RUNTIME_DIR: /tmp/keypose-<uid>, which open() makes
    // with mode 0700 and refuses unless it is this user's and 0700. Empty otherwise.
    std::string privateBase;
};
// Does not create anything. Per-user folder: $XDG_DATA_HOME/keypose/libraries/<16 hex digits of
// XXH3-64 of the absolute root>/, else ~/.local/share/keypose/libraries/<…>/.
// else $XDG_RUNTIME_DIR/keypose/…, else /tmp/keypose-<uid>/keypose/… (privateBase).
Location locate(const std::string& root, const std::string& dbDirOverride = {});

// True when `rel`, a path read from database content, names something inside `root`: not empty,
// not absolute, no ".." component, no NUL byte, and (resolveLinks) the resolved path still under
// the resolved root. Every path made from library.db content goes through it (issue 14).
bool insideRoot(const std::string& root, const std::string& rel, bool resolveLinks = true);

// Makes `loc.dbDir` (and a private /tmp base) and refuses what would put the databases where a
// planted link points or where this user cannot write. LibraryError with the folder and why.
// `defaultFolder`: dbDir is the library's own .keypose (no --db override).
void prepareDatabaseFolder(const Location& loc, bool defaultFolder);

// True when `path` is `root` or inside it (both already resolved, '/' separated).
bool under(const std::string& path, const std::string& root);
// The path with every link resolved as far as it exists, else made absolute and normal.
std::string canonicalOr(const std::string& path);

} // namespace keypose::library
