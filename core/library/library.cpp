#include "core/library/library.h"

#include "core/formats/asf_amc.h"
#include "core/formats/clip_loader.h"
#include "core/formats/safe_open.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/role_mapping_store.h"
#include "core/library/analysis_codec.h"
#include "core/library/pose_descriptor.h"
#include "core/library/store.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <thread>
#include <unistd.h>
#include <unordered_map>
#include <xxhash.h>

namespace fs = std::filesystem;

namespace keypose::library {
namespace {

// Bump when the engine's results or the cached layout change: every clip is analysed again.
// 2: roles from the structure, noise floor; 3: pose descriptors upright (Z-up rigs), and of
// the frames a person added by hand.
constexpr int kAnalysisVersion = 3;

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

std::string hashText(const std::string& text)
{
    const XXH128_hash_t h = XXH3_128bits(text.data(), text.size());
    const unsigned long long parts[2] = { h.high64, h.low64 };
    return hex(parts, sizeof parts);
}

// Content hash of a whole file (XXH3-128, streamed). Throws when unreadable or not a regular
// file (a FIFO swapped in after the scan gives an error, never a hang: openRegularFile), or a
// symlink when `noFollow` (a file the walk saw as a plain file, replaced by a link since).
std::string hashFile(const std::string& path, bool noFollow = false)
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

struct FileStat {
    std::string relPath;
    std::string format;
    std::int64_t size = 0;
    std::int64_t mtimeNs = 0;
    bool link = false; // a symlink (to a file inside the library, or --follow-links)
};

bool statFile(const std::string& path, std::int64_t& size, std::int64_t& mtimeNs)
{
    struct stat st { };
    if (::stat(path.c_str(), &st) != 0)
        return false;
    size = st.st_size;
    mtimeNs = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
    return true;
}

std::string lower(std::string s)
{
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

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

struct Scan {
    std::vector<FileStat> files;
    std::vector<std::pair<std::string, std::string>> skipped; // relPath, why
};

// Every .bvh, .amc, .c3d, .gltf, .glb and .fbx under the root (a glTF is indexed by its first
// animation, an FBX by its first take with curves); hidden folders (.keypose, .git) are skipped, and so are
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
        const std::string ext = lower(p.extension().string());
        if (ext != ".bvh" && ext != ".amc" && ext != ".c3d" && ext != ".gltf" && ext != ".glb"
            && ext != ".fbx")
            continue;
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
        f.format = ext == ".bvh" ? "bvh"
            : ext == ".amc"        ? "asf-amc"
            : ext == ".c3d"        ? "c3d"
            : ext == ".fbx"        ? "fbx"
                                   : "gltf";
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

// What decides whether a failure is worth trying again (docs/library.md): the file's size,
// mtime, ctime (chmod, chown and rename change it) and readability, and the same of an .amc's
// skeleton. A stored failure is retried when any of them changed.
std::string failureStamp(const std::string& absPath, const std::string& format)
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
    if (format == "asf-amc") {
        try {
            stamp += "|" + stampOf(findAsfFor(absPath));
        } catch (const std::exception&) {
            stamp += "|no-skeleton";
        }
    }
    return stamp;
}

NameValues paramsToValues(const Params& p)
{
    NameValues v = p.list();
    // list() shows fps 0 as "clip", which set() does not read back.
    for (auto& [name, value] : v)
        if (name == "fps" && p.fps <= 0)
            value = "0";
    for (const auto& [role, joint] : p.roleMap)
        v.emplace_back("map." + role, joint);
    return v;
}

void applyValues(Params& p, const NameValues& values)
{
    for (const auto& [n, v] : values)
        p.set(n, v);
}

// What an analysis depends on besides the motion file: for AMC its skeleton file (by path,
// size and time: a touched .asf re-analyses its clips, docs/library.md).
std::string skeletonStamp(const std::string& absPath, const std::string& format)
{
    if (format != "asf-amc")
        return "";
    try {
        const std::string asf = findAsfFor(absPath);
        std::int64_t size = 0, mtime = 0;
        statFile(asf, size, mtime);
        return fs::path(asf).filename().string() + ":" + std::to_string(size) + ":"
            + std::to_string(mtime);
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

// Pose descriptors of `frames` (file frames; those outside the clip are skipped).
StoredDescriptors descriptorsOf(std::int64_t clipId, const Clip& clip, const RoleMap& roles,
                                const std::set<int>& frames)
{
    StoredDescriptors out;
    out.clipId = clipId;
    // A generic skeleton (no human roles: a creature, a marker cloud of unknown labels) has no
    // joint per role, so no descriptor: pose search covers the human clips only.
    if (roles.generic
        || std::any_of(roles.joints.begin(), roles.joints.end(),
                       [&](int j) { return j < 0 || j >= clip.skeleton.jointCount(); })
        || roles.pelvis < 0 || roles.pelvis >= clip.skeleton.jointCount())
        return out;
    const double height = restBodyHeight(clip.skeleton, roles);
    Pose pose;
    for (int f : frames) {
        if (f < 0 || f >= clip.motion.frameCount())
            continue;
        computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
        const Descriptor d = poseDescriptor(pose, roles, height);
        out.frames.push_back(f);
        out.values.insert(out.values.end(), d.begin(), d.end());
    }
    return out;
}

// The role map analyse() would use: the clip's parameters, else the library-wide mapping.
Params withMapping(Params params, const Clip& clip, const RoleMappingStore* mappings)
{
    if (mappings && params.roleMap.empty()) {
        try { // an unreadable mapping file is not this clip's problem
            if (auto m = mappings->lookup(skeletonSignature(clip.skeleton)))
                params.roleMap = *m;
        } catch (const std::exception&) {
        }
    }
    return params;
}

// The clip as the library reads it: at the library's or the clip's frame rate override. Unless
// the library follows links (index --follow-links), a clip or .asf that resolves to outside the
// library (a link planted after indexing) is refused before anything is read.
Clip loadForLibrary(
    const std::string& path, const Params& params, const std::string& realRoot, bool followLinks)
{
    LoadOptions load;
    if (params.fps > 0)
        load.fps = params.fps;
    auto checkInside = [&](const std::string& file) {
        if (!followLinks && !under(canonicalOr(file), realRoot))
            throw ParseError(file, 0, 0,
                "expected a file inside the library, found a link to outside it (not read; "
                "index --follow-links allows it)");
    };
    checkInside(path);
    if (lower(fs::path(path).extension().string()) == ".amc") {
        load.asfPath = findAsfFor(path);
        checkInside(load.asfPath);
    }
    return loadClip(path, load);
}

std::vector<int> addedFrames(const KeyposeEdits& edits)
{
    std::vector<int> out;
    for (auto [frame, on] : edits.overrides)
        if (on)
            out.push_back(frame);
    return out;
}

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
        const Params params = withMapping(w.params, clip, mappings);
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

} // namespace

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
    fs::path base;
    if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg && fs::path(xdg).is_absolute())
        base = xdg;
    else if (const char* home = std::getenv("HOME"); home && *home)
        base = fs::path(home) / ".local" / "share";
    else if (const char* run = std::getenv("XDG_RUNTIME_DIR");
             run && *run && fs::path(run).is_absolute())
        base = run; // per-user, mode 0700, made by the login manager
    else {
        // Anyone can create a name in /tmp first: Library::open makes it 0700 and checks it.
        base = fs::temp_directory_path(ec) / ("keypose-" + std::to_string(::getuid()));
        loc.privateBase = base.string();
    }
    const XXH64_hash_t h = XXH3_64bits(loc.root.data(), loc.root.size());
    char name[17];
    std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(h));
    loc.dbDir = (base / "keypose" / "libraries" / name).string();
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

struct Library::Impl {
    Location location;
    mutable std::mutex mutex; // guards `store` (the connection of the calling threads)
    std::unique_ptr<Store> store;
    std::shared_ptr<RoleMappingStore> mappings; // role_mappings.json beside library.db

    // Pose search data, reloaded when cache.db changed (PRAGMA data_version, any connection).
    struct Entry {
        std::int64_t clip;
        int frame;
    };
    mutable std::vector<Entry> entries;
    mutable std::vector<float> values;
    // Each clip's entries are contiguous (one cache row per clip): [first, last) per clip.
    mutable std::unordered_map<std::int64_t, std::pair<size_t, size_t>> ranges;
    mutable std::unordered_map<std::int64_t, std::vector<int>> automatic;
    mutable std::int64_t loadedVersion = -1;
    mutable std::atomic<int> localWrites { 0 };
    mutable int loadedLocalWrites = -1;

    // Runs a step that reads or writes cache.db; when it fails because cache.db is damaged
    // (Store::cacheDamaged), the cache is rebuilt (one line on stderr) and the step run again.
    // library.db is never touched by this path.
    template <class F> auto withCache(Store& s, F&& step) const -> decltype(step())
    {
        try {
            return step();
        } catch (const std::exception& e) {
            if (!s.cacheDamaged(e))
                throw;
            s.rebuildCache(e.what());
            ++localWrites;
            return step();
        }
    }

    std::string realRoot; // the root with every link resolved
    std::atomic<bool> followLinks { false }; // library.db meta "follow_links" (--follow-links)

    std::string abs(const std::string& rel) const
    {
        return (fs::path(location.root) / rel).string();
    }
    // The file of a clip whose path came from library.db: refused when the path leaves the
    // library (a crafted rel_path such as "../../x.bvh"; docs/library.md "Hostile folders").
    std::string clipPath(const std::string& rel) const
    {
        if (!insideRoot(location.root, rel, false))
            throw LibraryError(abs(rel)
                + ": error: invalid clip: its stored path leads outside "
                  "the library (not read)");
        return abs(rel);
    }
    Clip load(const std::string& rel, const Params& p) const
    {
        return loadForLibrary(clipPath(rel), p, realRoot, followLinks);
    }

    Params paramsFor(const Store& s, std::int64_t id) const
    {
        Params p;
        applyValues(p, s.libraryParams());
        applyValues(p, s.clipOverrides(id));
        return p;
    }

    ClipRow row(const StoredClip& c, const CacheEntry* e, const KeyposeEdits* edits,
                std::vector<std::string> tags = {}, bool hasTruth = false) const
    {
        ClipRow r;
        r.id = c.id;
        r.relPath = c.relPath;
        r.format = c.format;
        r.size = c.size;
        r.mtimeNs = c.mtimeNs;
        r.missing = c.missing;
        r.note = c.note;
        r.rating = c.rating;
        r.label = parseLabel(c.label).value_or(ColourLabel::None);
        r.tags = std::move(tags);
        r.hasTruth = hasTruth;
        r.edited = edits && !edits->empty();
        if (e) {
            r.frames = e->frames;
            r.fps = e->fps;
            r.duration = e->fps > 0 ? e->frames / e->fps : 0;
            r.joints = e->joints;
            r.layout = e->layout;
            r.problem = e->problem;
            r.analysed = e->problem.empty();
            if (r.analysed) {
                r.automaticKeyposes = static_cast<int>(e->automatic.size());
                r.automatic = e->automatic;
                r.keyposes = edits ? applyEdits(e->automatic, *edits) : e->automatic;
            }
        }
        return r;
    }

    void loadSearchData() const
    {
        withCache(*store, [&] { loadSearchDataOnce(); });
    }

    void loadSearchDataOnce() const
    {
        sqlite3_stmt* st = nullptr;
        std::int64_t version = 0;
        if (sqlite3_prepare_v2(store->handle(), "PRAGMA cache.data_version", -1, &st, nullptr)
                == SQLITE_OK
            && sqlite3_step(st) == SQLITE_ROW)
            version = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
        if (version == loadedVersion && localWrites == loadedLocalWrites)
            return;
        entries.clear();
        values.clear();
        ranges.clear();
        automatic.clear();
        for (StoredDescriptors& d : store->descriptors()) {
            if (d.values.size() != d.frames.size() * kDescriptorSize)
                continue;
            const size_t first = entries.size();
            for (int f : d.frames)
                entries.push_back({ d.clipId, f });
            ranges[d.clipId] = { first, entries.size() };
            values.insert(values.end(), d.values.begin(), d.values.end());
        }
        for (auto& [id, e] : store->cacheEntries())
            automatic[id] = e.automatic;
        loadedVersion = version;
        loadedLocalWrites = localWrites;
    }

    // Index into entries/values of the stored descriptor of (clip, frame), or -1.
    long entryOf(std::int64_t clip, int frame) const
    {
        const auto r = ranges.find(clip);
        if (r != ranges.end())
            for (size_t i = r->second.first; i < r->second.second; ++i)
                if (entries[i].frame == frame)
                    return static_cast<long>(i);
        return -1;
    }

    // Keyposes after edits without a descriptor — frames a person added since the clip was
    // indexed — get one now, computed from the file outside the lock and kept in cache.db, so
    // that pose search covers every keypose. Each clip is tried once per Library object.
    void completeDescriptors(std::unique_lock<std::mutex>& lock,
                             const std::map<std::int64_t, KeyposeEdits>& edits,
                             const std::set<std::int64_t>& missing) const
    {
        std::vector<std::pair<StoredClip, std::set<int>>> todo;
        for (const auto& [id, ed] : edits) {
            auto a = automatic.find(id);
            if (missing.count(id) || a == automatic.end() || triedDescriptors.count(id))
                continue;
            std::set<int> need;
            for (int f : addedFrames(ed))
                if (entryOf(id, f) < 0)
                    need.insert(f);
            if (need.empty())
                continue;
            if (auto c = store->clip(id))
                todo.emplace_back(*c, std::move(need));
        }
        if (todo.empty())
            return;
        std::vector<std::pair<std::int64_t, Params>> params;
        for (auto& [c, need] : todo) {
            triedDescriptors.insert(c.id);
            params.emplace_back(c.id, paramsFor(*store, c.id));
        }
        lock.unlock();
        std::vector<StoredDescriptors> computed;
        for (size_t i = 0; i < todo.size(); ++i) {
            try { // a file that changed or vanished waits for the next index
                const Clip clip = load(todo[i].first.relPath, params[i].second);
                const RoleMap roles
                    = findRoles(clip.skeleton, withMapping(params[i].second, clip, mappings.get()).roleMap);
                computed.push_back(descriptorsOf(todo[i].first.id, clip, roles, todo[i].second));
            } catch (const std::exception&) {
            }
        }
        lock.lock();
        try {
            Store::Transaction tx(*store);
            for (const StoredDescriptors& d : computed)
                store->addDescriptors(d);
            tx.commit();
        } catch (const std::exception&) { // the cache is disposable: search without them
        }
        ++localWrites;
        loadSearchData();
    }
    mutable std::set<std::int64_t> triedDescriptors;
};

Library::Library()
    : m(std::make_unique<Impl>())
{
}
Library::~Library() = default;

std::unique_ptr<Library> Library::open(const std::string& root, const std::string& dbDir)
{
    std::unique_ptr<Library> lib(new Library());
    lib->m->location = locate(root, dbDir);
    const Location& loc = lib->m->location;
    if (!fs::is_directory(loc.root))
        throw LibraryError(loc.root + ": error: not a folder");
    if (!loc.privateBase.empty())
        ensurePrivateFolder(loc.privateBase);
    refuseLinks(loc, dbDir.empty());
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
    refuseLinks(loc, dbDir.empty()); // again: the folder may have been made by now
    lib->m->realRoot = canonicalOr(loc.root);
    lib->m->store = std::make_unique<Store>(loc.dbDir);
    lib->m->followLinks = lib->m->store->meta("follow_links") == "1";
    lib->m->mappings = std::make_shared<RoleMappingStore>(loc.dbDir);
    if (lib->m->store->meta("root").empty())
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
    IndexSummary summary;
    const std::string& root = m->location.root;
    // The indexer's own connection: the callers' connection stays free for the UI meanwhile.
    // Every page of cache.db is checked here (quick_check), not at every open: a damaged page
    // no read touches would otherwise stay damaged for good.
    Store store(m->location.dbDir, Store::CacheCheck::Full);
    const int jobs = std::max(
        1, options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency()));
    auto cancelled = [&] { return options.cancel && options.cancel->load(); };

    auto runPool = [&](int count, const std::function<void(int)>& task) {
        std::atomic<int> next { 0 };
        auto worker = [&] {
            if (options.lowPriority)
                lowerThreadPriority();
            for (int i = next++; i < count && !cancelled(); i = next++)
                task(i);
        };
        std::vector<std::jthread> pool;
        for (int t = 0; t < std::min(jobs, std::max(1, count)); ++t)
            pool.emplace_back(worker);
    };

    // 1. Scan and compare identities: path + size + mtime; a content hash for the rest.
    m->followLinks = store.meta("follow_links") == "1";
    Scan walked = scan(root, m->followLinks);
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
    runPool(static_cast<int>(toHash.size()), [&](int k) {
        const size_t i = toHash[k];
        try {
            hashes[i] = hashFile(m->abs(files[i].relPath), !files[i].link);
        } catch (const std::exception& e) {
            hashErrors[i] = e.what();
        }
    });
    if (cancelled()) {
        summary.cancelled = true;
        return summary;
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
                        hashes[i] = hashFile(m->abs(files[i].relPath), !files[i].link);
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
            const std::string sidecar = sidecarPath(m->abs(f.relPath));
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

    // 2. Analyse what has no result for its current inputs (new, changed, stale, or left over
    // by a cancelled or killed run).
    stored = store.clips();
    const std::map<std::int64_t, CacheEntry> cache
        = m->withCache(store, [&] { return store.cacheEntries(); });
    Params libParams;
    applyValues(libParams, store.libraryParams());
    const std::string mappings = mappingStamp(m->location.dbDir);
    const std::map<std::int64_t, KeyposeEdits> allEdits = store.allEdits();
    std::vector<Work> work;
    for (const StoredClip& c : stored) {
        if (c.missing) {
            ++summary.missing;
            continue;
        }
        Params p = libParams;
        applyValues(p, store.clipOverrides(c.id));
        const std::string path = m->abs(c.relPath);
        const std::string key = inputKey(c, p, skeletonStamp(path, c.format) + mappings);
        auto e = cache.find(c.id);
        if (e != cache.end() && e->second.problem.empty() && e->second.inputKey == key)
            continue;
        // A failure is kept under a key that also holds the file's stat (failureStamp): it is
        // tried again when that changed, or with IndexOptions::retry.
        const std::string failureKey = hashText(key + "|" + failureStamp(path, c.format));
        if (e != cache.end() && !e->second.problem.empty() && !options.retry
            && e->second.inputKey == failureKey) {
            ++summary.failed;
            summary.failures.emplace_back(c.relPath, e->second.problem);
            continue;
        }
        auto ed = allEdits.find(c.id);
        work.push_back({ c, p, key, failureKey,
            ed == allEdits.end() ? std::vector<int> {} : addedFrames(ed->second) });
    }
    std::vector<std::int64_t> keep;
    for (const StoredClip& c : stored)
        keep.push_back(c.id);
    m->withCache(store, [&] {
        Store::Transaction tx(store);
        store.dropCacheExcept(keep);
        tx.commit();
    });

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
            if (options.progress) {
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
                options.progress(pr);
            }
            try {
                Result r = analyseClip(
                    root, m->realRoot, m->followLinks, work[i], options.cancel, m->mappings.get());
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
            m->withCache(store, [&] {
                Store::Transaction tx(store);
                for (const Result& r : batch)
                    store.storeResult(r.entry, r.blob, r.descriptors);
                tx.commit();
            });
            m->localWrites++;
            for (const Result& r : batch) {
                ++summary.analysed;
                const Work& w = *workById[r.entry.clipId];
                if (!r.entry.problem.empty()) {
                    ++summary.failed;
                    summary.failures.emplace_back(w.clip.relPath, r.entry.problem);
                }
                if (options.clipDone) {
                    const KeyposeEdits edits = store.edits(w.clip.id);
                    options.clipDone(m->row(w.clip, &r.entry, &edits));
                }
            }
        }
        if (last && batch.empty())
            break;
    }
    producer.join();
    if (options.progress && !cancelled())
        options.progress({ total, total, "", 0 });
    summary.cancelled = cancelled() && summary.analysed < total;
    std::sort(summary.failures.begin(), summary.failures.end());
    return summary;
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
    std::lock_guard lock(m->mutex);
    const auto c = m->store->clip(id);
    if (!c)
        return std::nullopt;
    const auto cache = m->withCache(*m->store, [&] { return m->store->cacheEntries(); });
    const KeyposeEdits edits = m->store->edits(id);
    auto e = cache.find(id);
    return m->row(*c, e == cache.end() ? nullptr : &e->second, &edits, m->store->tags(id),
        m->store->hasTruth(id));
}

std::optional<ClipRow> Library::clipByPath(const std::string& relPath) const
{
    std::int64_t id = 0;
    {
        std::lock_guard lock(m->mutex);
        for (const StoredClip& c : m->store->clips())
            if (c.relPath == relPath)
                id = c.id;
    }
    return id ? clip(id) : std::nullopt;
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

bool Library::followLinks() const
{
    std::lock_guard lock(m->mutex);
    return m->followLinks;
}

void Library::setFollowLinks(bool follow)
{
    std::lock_guard lock(m->mutex);
    m->store->setMeta("follow_links", follow ? "1" : "0");
    m->followLinks = follow;
}

std::optional<Analysis> Library::analysis(std::int64_t id) const
{
    std::lock_guard lock(m->mutex);
    const auto c = m->store->clip(id);
    if (!c || c->missing)
        return std::nullopt;
    const Params p = m->paramsFor(*m->store, id);
    const std::string key = inputKey(
        *c, p, skeletonStamp(m->abs(c->relPath), c->format) + mappingStamp(m->location.dbDir));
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

void Library::setEdits(std::int64_t id, const KeyposeEdits& edits)
{
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    m->store->replaceEdits(id, edits);
    tx.commit();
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

void Library::exportEdits(std::int64_t id, const std::string& sidecar) const
{
    std::optional<StoredClip> c;
    KeyposeEdits e;
    {
        std::lock_guard lock(m->mutex);
        c = m->store->clip(id);
        if (!c)
            throw LibraryError("no clip with id " + std::to_string(id));
        e = m->store->edits(id);
    }
    const std::string path = sidecar.empty() ? sidecarPath(m->clipPath(c->relPath)) : sidecar;
    saveEdits(path, fs::path(c->relPath).filename().string(), e);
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

namespace {
// Every id must name a clip; checked inside the write transaction, so nothing is stored when
// one does not.
void requireClips(const Store& store, const std::vector<std::int64_t>& ids)
{
    for (std::int64_t id : ids)
        if (!store.clip(id))
            throw LibraryError("no clip with id " + std::to_string(id) + " (nothing stored)");
}
} // namespace

void Library::setRating(const std::vector<std::int64_t>& ids, int rating)
{
    if (rating < 0 || rating > kMaxRating)
        throw LibraryError("rating " + std::to_string(rating)
            + ": error: a rating is 0 to " + std::to_string(kMaxRating) + " stars");
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    requireClips(*m->store, ids);
    for (std::int64_t id : ids)
        m->store->setRating(id, rating);
    tx.commit();
}

void Library::setLabel(const std::vector<std::int64_t>& ids, ColourLabel label)
{
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    requireClips(*m->store, ids);
    for (std::int64_t id : ids)
        m->store->setLabel(id, labelName(label));
    tx.commit();
}

void Library::addTag(const std::vector<std::int64_t>& ids, const std::string& tag)
{
    const std::string t = normaliseTag(tag);
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    requireClips(*m->store, ids);
    for (std::int64_t id : ids)
        m->store->addTag(id, t);
    tx.commit();
}

void Library::removeTag(const std::vector<std::int64_t>& ids, const std::string& tag)
{
    const std::string t = normaliseTag(tag);
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    requireClips(*m->store, ids);
    for (std::int64_t id : ids)
        m->store->removeTag(id, t);
    tx.commit();
}

Curation Library::curation(std::int64_t id) const
{
    std::lock_guard lock(m->mutex);
    const auto c = m->store->clip(id);
    if (!c)
        throw LibraryError("no clip with id " + std::to_string(id));
    return { c->rating, parseLabel(c->label).value_or(ColourLabel::None), m->store->tags(id) };
}

std::vector<std::string> Library::allTags() const
{
    std::map<std::int64_t, std::vector<std::string>> tags;
    {
        std::lock_guard lock(m->mutex);
        tags = m->store->allTags();
    }
    // Keyed by the ASCII-lower-cased tag (NOCASE): sorted and once per spelling class.
    std::map<std::string, std::string> byKey;
    for (const auto& [id, list] : tags)
        for (const std::string& t : list) {
            std::string key = t;
            for (char& c : key)
                c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            byKey.emplace(std::move(key), t);
        }
    std::vector<std::string> out;
    for (auto& [key, t] : byKey)
        out.push_back(t);
    return out;
}

bool Library::forget(std::int64_t id)
{
    std::lock_guard lock(m->mutex);
    const bool done = m->withCache(*m->store, [&] {
        Store::Transaction tx(*m->store);
        const auto c = m->store->clip(id);
        if (!c || !c->missing)
            return false;
        m->store->deleteClip(id);
        tx.commit();
        return true;
    });
    if (done)
        m->localWrites++;
    return done;
}

Params Library::libraryParams() const
{
    std::lock_guard lock(m->mutex);
    Params p;
    applyValues(p, m->store->libraryParams());
    return p;
}

void Library::setLibraryParams(const Params& p)
{
    p.validate();
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    m->store->setLibraryParams(paramsToValues(p));
    tx.commit();
}

void Library::setLibraryParam(const std::string& name, const std::string& value)
{
    changeLibraryParams({ { name, value } });
}

void Library::changeLibraryParams(const std::vector<std::pair<std::string, std::string>>& changes)
{
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    // Checked together with what is stored now (inside the write transaction).
    Params check;
    applyValues(check, m->store->libraryParams());
    applyValues(check, changes); // throws AnalysisError on a bad name or value
    check.validate();
    for (const auto& [name, value] : changes)
        m->store->setLibraryParam(name, value);
    tx.commit();
}

Params Library::clipParams(std::int64_t id) const
{
    std::lock_guard lock(m->mutex);
    return m->paramsFor(*m->store, id);
}

void Library::setClipOverrides(std::int64_t id, const NameValues& o)
{
    Params check = clipParams(id);
    applyValues(check, o); // throws AnalysisError on a bad name or value
    check.validate();
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    m->store->setClipOverrides(id, o);
    tx.commit();
}

void Library::setClipParam(
    std::int64_t id, const std::string& name, const std::optional<std::string>& value)
{
    if (value) {
        Params check = clipParams(id);
        check.set(name, *value); // throws AnalysisError on a bad name or value
        check.validate();
    }
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    if (!m->store->clip(id))
        throw LibraryError("no clip with id " + std::to_string(id));
    m->store->setClipParam(id, name, value);
    tx.commit();
}

void Library::changeClipParams(std::int64_t id, const NameValues& changes)
{
    std::lock_guard lock(m->mutex);
    Store::Transaction tx(*m->store);
    if (!m->store->clip(id))
        throw LibraryError("no clip with id " + std::to_string(id));
    // Checked with what is stored now, inside the write transaction.
    Params check = m->paramsFor(*m->store, id);
    applyValues(check, changes); // throws AnalysisError on a bad name or value
    check.validate();
    for (const auto& [name, value] : changes)
        m->store->setClipParam(id, name, value);
    tx.commit();
}

std::optional<std::vector<unsigned char>> Library::thumbnail(
    std::int64_t id, int frame, int size) const
{
    std::lock_guard lock(m->mutex);
    return m->withCache(*m->store, [&] { return m->store->thumbnail(id, frame, size); });
}

void Library::storeThumbnail(
    std::int64_t id, int frame, int size, const std::vector<unsigned char>& png)
{
    std::lock_guard lock(m->mutex);
    m->withCache(*m->store, [&] { m->store->storeThumbnail(id, frame, size, png); });
}

void Library::prepareSearch() const
{
    std::lock_guard lock(m->mutex);
    m->loadSearchData();
}

bool Library::searchPrepared() const
{
    std::lock_guard lock(m->mutex);
    return m->loadedVersion >= 0 && m->loadedLocalWrites == m->localWrites;
}

std::vector<Library::Match> Library::similar(
    std::int64_t clipId, int frame, int top, bool mirror) const
{
    SimilarOptions options;
    options.top = top;
    options.mirror = mirror;
    return similar(clipId, frame, options);
}

std::vector<Library::Match> Library::similar(
    std::int64_t clipId, int frame, const SimilarOptions& options) const
{
    const bool mirror = options.mirror;
    std::unique_lock lock(m->mutex);
    m->loadSearchData();
    const std::map<std::int64_t, KeyposeEdits> edits = m->store->allEdits();
    std::set<std::int64_t> missing;
    for (const StoredClip& c : m->store->clips())
        if (c.missing)
            missing.insert(c.id);

    // The query: a stored descriptor, or computed from the file for any other frame.
    Descriptor query {};
    if (const long i = m->entryOf(clipId, frame); i >= 0) {
        std::copy_n(m->values.begin() + i * kDescriptorSize, kDescriptorSize, query.begin());
    } else {
        const auto c = m->store->clip(clipId);
        if (!c)
            throw LibraryError("no clip with id " + std::to_string(clipId));
        const Params p = m->paramsFor(*m->store, clipId);
        lock.unlock();
        const Clip clip = m->load(c->relPath, p);
        if (frame < 0 || frame >= clip.motion.frameCount())
            throw LibraryError(c->relPath + ": error: frame " + std::to_string(frame)
                + " is outside the clip (0–" + std::to_string(clip.motion.frameCount() - 1) + ")");
        const RoleMap roles = findRoles(clip.skeleton, withMapping(p, clip, m->mappings.get()).roleMap);
        const StoredDescriptors d = descriptorsOf(clipId, clip, roles, { frame });
        if (d.values.size() < kDescriptorSize)
            throw LibraryError(c->relPath + ": error: no human joint roles (a generic skeleton); "
                "pose search covers human skeletons only");
        std::copy_n(d.values.begin(), kDescriptorSize, query.begin());
        lock.lock();
        m->loadSearchData();
    }
    m->completeDescriptors(lock, edits, missing);
    const Descriptor queryMirrored = mirrored(query);

    // A linear scan: ~26,000 keyposes for the CMU database is well under a millisecond per
    // thousand (docs/library.md); an index only pays at millions.
    std::vector<Match> out;
    std::int64_t current = -1;
    std::set<int> keyposes;
    for (size_t i = 0; i < m->entries.size(); ++i) {
        const auto& e = m->entries[i];
        if (e.clip != current) {
            current = e.clip;
            keyposes.clear();
            if (!missing.count(e.clip)) {
                const auto& automatic = m->automatic[e.clip];
                auto ed = edits.find(e.clip);
                const std::vector<int> k
                    = ed == edits.end() ? automatic : applyEdits(automatic, ed->second);
                keyposes.insert(k.begin(), k.end());
            }
        }
        if (!keyposes.count(e.frame))
            continue;
        if (options.excludeQueryClip && e.clip == clipId)
            continue;
        const float* v = m->values.data() + i * kDescriptorSize;
        const double d = descriptorDistance(query.data(), v);
        Match match { e.clip, e.frame, d, false };
        if (mirror) {
            const double dm = descriptorDistance(queryMirrored.data(), v);
            if (dm < d)
                match = { e.clip, e.frame, dm, true };
        }
        out.push_back(match);
    }
    auto byDistance = [](const Match& a, const Match& b) {
        return a.distance != b.distance ? a.distance < b.distance
                                        : std::tie(a.clip, a.frame) < std::tie(b.clip, b.frame);
    };
    if (options.accept) {
        // Asked once per clip, not per keypose (the window's predicate looks a row up).
        std::map<std::int64_t, bool> allowed;
        std::erase_if(out, [&](const Match& mt) {
            auto [it, fresh] = allowed.try_emplace(mt.clip, false);
            if (fresh)
                it->second = options.accept(mt.clip);
            return !it->second;
        });
    }
    if (options.bestPerClip) {
        // Each clip's nearest keypose (ties: the earlier frame, as byDistance orders them).
        std::map<std::int64_t, Match> best;
        for (const Match& mt : out) {
            auto [it, fresh] = best.try_emplace(mt.clip, mt);
            if (!fresh && byDistance(mt, it->second))
                it->second = mt;
        }
        out.clear();
        for (const auto& [id, mt] : best)
            out.push_back(mt);
    }
    const size_t n = std::min(out.size(), static_cast<size_t>(std::max(0, options.top)));
    std::partial_sort(out.begin(), out.begin() + n, out.end(), byDistance);
    out.resize(n);
    return out;
}

} // namespace keypose::library
