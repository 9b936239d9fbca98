// The scanner (docs/library.md "Identity"): walks the library folder (skipping hostile names),
// hashes what changed, and matches files to the stored clips by path + size + mtime, else by
// content hash — a move keeps the clip's id and edits; a file gone leaves its clip missing.
// Which names are clips, and which files a clip's reader reads besides it, the reader registry
// says (core/formats/reader_registry: readerFor, companionFiles).
#pragma once

#include "core/library/library_types.h"

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace keypose::library {

class Store;

struct FileStat {
    std::string relPath;
    std::string format;
    std::int64_t size = 0;
    std::int64_t mtimeNs = 0;
    bool link = false; // a symlink (to a file inside the library, or --follow-links)
};

struct Scan {
    std::vector<FileStat> files;
    std::vector<std::pair<std::string, std::string>> skipped; // relPath, why
};

// Every clip under the root (a file some reader of core/formats/reader_registry reads); hidden folders (.keypose, .git) are skipped, and so
// are (reported) clip names that are not regular files and, unless `followLinks`, symlinks
// whose target is outside the library. Folder links are never followed.
Scan scan(const std::string& root, bool followLinks);

// Content hash of a whole file (XXH3-128, streamed; 32 hex digits). Throws when unreadable or
// not a regular file, or a symlink when `noFollow`.
std::string hashFile(const std::string& path, bool noFollow = false);
// XXH3-128 of a text, 32 hex digits.
std::string hashText(const std::string& text);
// stat(): false when absent.
bool statFile(const std::string& path, std::int64_t& size, std::int64_t& mtimeNs);
std::string lower(std::string s); // ASCII

// Runs task(0) … task(count - 1) on the indexer's workers (returns when all are done).
using Pool = std::function<void(int count, const std::function<void(int)>& task)>;

// Step 1 of Library::index: scans the folder and brings the stored identities up to date in
// one write transaction — changed, moved, new (with a sidecar's edits imported once) and
// missing clips — counting them and the failures and skips in `summary`. Returns the ids of
// the clips added; empty with summary.cancelled when cancelled while hashing.
std::vector<std::int64_t> identifyFiles(Store& store, const std::string& root, bool followLinks,
    const Pool& pool, const std::function<bool()>& cancelled, IndexSummary& summary);

} // namespace keypose::library
