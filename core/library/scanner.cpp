#include "core/library/scanner.h"

#include "core/formats/reader_registry.h"
#include "core/formats/safe_open.h"
#include "core/keypose/edits.h"
#include "core/library/library_error.h"
#include "core/library/location.h"
#include "core/library/store.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <sys/stat.h>
#include <unordered_map>
#include <xxhash.h>

namespace fs = std::filesystem;

namespace keypose::library {
namespace {

std::string hex(const void* data, size_t bytes)
{
    static const char* digits = "0123456789abcdef";
    const auto* p = static_cast<const unsigned char*>(data);
    std::string out;
    for (size_t i = 0; i < bytes; ++i) {
        out += digits[p[i] >> 4];
        out += digits[p[i] & 15];
    }
    return out;
}

} // namespace

std::string hashText(const std::string& text)
{
    const XXH128_hash_t h = XXH3_128bits(text.data(), text.size());
    const unsigned long long parts[2] = { h.high64, h.low64 };
    return hex(parts, sizeof parts);
}

// Content hash of a whole file (XXH3-128, streamed). Throws when unreadable or not a regular
// file (a FIFO swapped in after the scan gives an error, never a hang: openRegularFile), or a
// symlink when `noFollow` (a file the walk saw as a plain file, replaced by a link since).
std::string hashFile(const std::string& path, bool noFollow)
{
    FilePtr file = openRegularFile(path, nullptr, OpenFlags { noFollow });
    std::FILE* f = file.get();
    XXH3_state_t* state = XXH3_createState();
    XXH3_128bits_reset(state);
    std::vector<char> buf(1 << 20);
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0)
        XXH3_128bits_update(state, buf.data(), n);
    const bool bad = std::ferror(f);
    file.reset();
    const XXH128_hash_t h = XXH3_128bits_digest(state);
    XXH3_freeState(state);
    if (bad)
        throw LibraryError(path + ": error: read error");
    const unsigned long long parts[2] = { h.high64, h.low64 };
    return hex(parts, sizeof parts);
}

bool statFile(const std::string& path, std::int64_t& size, std::int64_t& mtimeNs)
{
    struct stat st { };
    if (::stat(path.c_str(), &st) != 0)
        return false;
    size = st.st_size;
    mtimeNs = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
    return true;
}

// Every file a reader reads (.bvh, .amc, .c3d, .gltf, .glb, .fbx) under the root (a glTF is
// indexed by its first animation, an FBX by its first take with curves); hidden folders
// (.keypose, .git) are skipped, and so are
// (reported, docs/library.md "Hostile folders") clip names that are not regular files (a FIFO
// or device would block whoever reads it) and, unless `followLinks`, symlinks whose target is
// outside the library. Folder links are never followed (the walk's default). Only
// non-throwing filesystem calls: one odd name never stops the walk.
Scan scan(const std::string& root, bool followLinks)
{
    Scan out;
    std::error_code ec;
    const std::string rootPrefix = fs::path(root).generic_string() + "/";
    const std::string realRoot = canonicalOr(root);
    fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec);
    if (ec)
        throw LibraryError(root + ": error: cannot list the folder: " + ec.message());
    for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec)
            break;
        const fs::path& p = it->path();
        const std::string name = p.filename().string();
        const fs::file_status link = it->symlink_status(ec);
        if (!name.empty() && name[0] == '.') {
            if (fs::is_directory(link))
                it.disable_recursion_pending();
            continue;
        }
        if (fs::is_directory(link))
            continue;
        const ClipReader* reader = readerForFile(p.filename().string());
        if (!reader)
            continue;
        const std::string format = reader->name;
        // The walk yields root/…: strip the prefix (fs::relative resolves symlinks per file).
        const std::string rel = p.generic_string().substr(rootPrefix.size());
        if (fs::is_symlink(link)) {
            std::error_code lec;
            const fs::path target = fs::canonical(p, lec);
            if (lec) {
                out.skipped.emplace_back(rel, "link to a missing file: skipped");
                continue;
            }
            if (!followLinks && !under(target.string(), realRoot)) {
                out.skipped.emplace_back(
                    rel, "link to outside the library: skipped (index --follow-links includes it)");
                continue;
            }
        }
        struct stat st { };
        if (::stat(p.c_str(), &st) != 0)
            continue; // gone since the walk listed it
        if (!S_ISREG(st.st_mode)) {
            out.skipped.emplace_back(
                rel, "not a regular file (" + fileKindText(st.st_mode) + "): skipped");
            continue;
        }
        FileStat f;
        f.link = fs::is_symlink(link);
        f.relPath = rel;
        f.format = format;
        f.size = st.st_size;
        f.mtimeNs
            = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
        out.files.push_back(std::move(f));
    }
    std::sort(out.files.begin(), out.files.end(),
        [](const FileStat& a, const FileStat& b) { return a.relPath < b.relPath; });
    std::sort(out.skipped.begin(), out.skipped.end());
    return out;
}

std::vector<std::int64_t> identifyFiles(Store& store, const std::string& root, bool followLinks,
    const Pool& pool, const std::function<bool()>& cancelled, IndexSummary& summary)
{
    auto abs = [&](const std::string& rel) { return (fs::path(root) / rel).string(); };
    // Walk, then compare identities: path + size + mtime; a content hash for the rest.
    Scan walked = scan(root, followLinks);
    const std::vector<FileStat>& files = walked.files;
    summary.skipped = std::move(walked.skipped);
    std::vector<StoredClip> stored = store.clips();
    std::unordered_map<std::string, size_t> byPath;
    for (size_t i = 0; i < stored.size(); ++i)
        byPath[stored[i].relPath] = i;
    std::vector<size_t> toHash; // indices into files
    std::vector<std::string> hashes(files.size());
    std::vector<bool> present(stored.size(), false);
    for (size_t i = 0; i < files.size(); ++i) {
        auto it = byPath.find(files[i].relPath);
        if (it != byPath.end()) {
            present[it->second] = true;
            const StoredClip& s = stored[it->second];
            if (s.size == files[i].size && s.mtimeNs == files[i].mtimeNs) {
                hashes[i] = s.contentHash;
                continue;
            }
        }
        toHash.push_back(i);
    }
    std::vector<std::string> hashErrors(files.size());
    pool(static_cast<int>(toHash.size()), [&](int k) {
        const size_t i = toHash[k];
        try {
            hashes[i] = hashFile(abs(files[i].relPath), !files[i].link);
        } catch (const std::exception& e) {
            hashErrors[i] = e.what();
        }
    });
    if (cancelled()) {
        summary.cancelled = true;
        return {};
    }

    std::vector<std::int64_t> added;
    {
        // Compared again under the write lock: another process may have indexed meanwhile.
        Store::Transaction tx(store);
        stored = store.clips();
        byPath.clear();
        for (size_t i = 0; i < stored.size(); ++i)
            byPath[stored[i].relPath] = i;
        present.assign(stored.size(), false);
        for (size_t i = 0; i < files.size(); ++i) {
            auto it = byPath.find(files[i].relPath);
            if (it == byPath.end())
                continue;
            present[it->second] = true;
            const StoredClip& sc = stored[it->second];
            if (hashes[i].empty() && hashErrors[i].empty()) {
                if (sc.size == files[i].size && sc.mtimeNs == files[i].mtimeNs) {
                    hashes[i] = sc.contentHash;
                } else {
                    try {
                        hashes[i] = hashFile(abs(files[i].relPath), !files[i].link);
                    } catch (const std::exception& e) {
                        hashErrors[i] = e.what();
                    }
                }
            }
        }
        // Clips whose file is gone, by content hash: a new path with that hash is a move — but
        // only when exactly one gone clip and exactly one new path have that hash. Otherwise
        // (identical files renamed together) the match is ambiguous and paths are kept: each
        // new path is a new clip, each gone one missing with its edits; never a guess that
        // could give one file's edits to another (docs/library.md).
        std::unordered_map<std::string, std::vector<size_t>> gone;
        for (size_t i = 0; i < stored.size(); ++i)
            if (!present[i])
                gone[stored[i].contentHash].push_back(i);
        std::unordered_map<std::string, int> newPaths; // hash → new paths with it
        for (size_t i = 0; i < files.size(); ++i)
            if (hashErrors[i].empty() && !byPath.count(files[i].relPath))
                ++newPaths[hashes[i]];
        for (size_t i = 0; i < files.size(); ++i) {
            const FileStat& f = files[i];
            if (!hashErrors[i].empty()) {
                summary.failures.emplace_back(f.relPath, hashErrors[i]);
                ++summary.failed;
                continue;
            }
            auto known = byPath.find(f.relPath);
            if (known != byPath.end()) {
                StoredClip& s = stored[known->second];
                const bool same = s.contentHash == hashes[i];
                if (same && s.size == f.size && s.mtimeNs == f.mtimeNs && !s.missing) {
                    ++summary.unchanged;
                    continue;
                }
                (same ? summary.unchanged : summary.changed)++;
                s.size = f.size;
                s.mtimeNs = f.mtimeNs;
                s.contentHash = hashes[i];
                s.format = f.format;
                s.missing = false;
                store.updateClip(s);
                continue;
            }
            auto moved = gone.find(hashes[i]);
            if (moved != gone.end() && moved->second.size() == 1 && newPaths[hashes[i]] == 1) {
                StoredClip& s = stored[moved->second.front()];
                gone.erase(moved);
                s.relPath = f.relPath;
                s.size = f.size;
                s.mtimeNs = f.mtimeNs;
                s.format = f.format;
                s.missing = false;
                store.updateClip(s);
                ++summary.moved;
                continue;
            }
            StoredClip s { 0, f.relPath, f.format, f.size, f.mtimeNs, hashes[i], false, "" };
            s.id = store.insertClip(s);
            added.push_back(s.id);
            ++summary.added;
            // An existing sidecar's edits come into the library once, when the clip is added.
            // loadEdits: absent or a name too long to exist (a 255-byte clip name) is no
            // sidecar; a FIFO or device is an error, never a hang.
            const std::string sidecar = sidecarPath(abs(f.relPath));
            try {
                const KeyposeEdits edits = loadEdits(sidecar);
                if (!edits.empty())
                    store.replaceEdits(s.id, edits);
            } catch (const std::exception& e) {
                summary.failures.emplace_back(f.relPath + ".keypose.json", e.what());
            }
        }
        for (const auto& [hash, indices] : gone)
            for (size_t i : indices)
                if (!stored[i].missing)
                    store.setMissing(stored[i].id, true);
        tx.commit();
    }
    return added;
}

} // namespace keypose::library
