// The library index on temporary copies of the shared clips: identity, re-analysis, moves,
// missing files, bad files, damaged databases, migrations, parameters, edits, pose search.
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/role_mapping_store.h"
#include "core/library/library.h"
#include "core/kinematics/pose_descriptor.h"
#include "core/library/sqlite_store.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <regex>
#include <sqlite3.h>

namespace keypose::library {
namespace {

namespace fs = std::filesystem;
using test::readFile;

using test::writeFile;

using test::TempDir;

// A few real clips of every layout: CMU BVH (two namings), ASF/AMC, Bandai Namco.
const std::vector<std::string> kSmall = { "bvh/07_01.bvh", "bvh/05_20.bvh", "bvh/07_02.bvh",
    "asf-amc/07.asf", "asf-amc/07_02.amc", "bvh-other/bandainamco_dataset-1_walk_normal_001.bvh" };

class LibraryTest : public ::testing::Test {
protected:
    TempDir tmp;
    fs::path root;

    void SetUp() override
    {
        if (!fs::exists(test::mocapDir() / kSmall[0])) {
            if (test::inCi())
                FAIL() << "missing real clips in " << test::mocapDir() << " (CI=true)";
            GTEST_SKIP() << "missing real clips in " << test::mocapDir();
        }
        root = tmp.path / "lib";
    }
    void copyClips(const std::vector<std::string>& rel)
    {
        for (const std::string& r : rel) {
            fs::create_directories((root / r).parent_path());
            fs::copy_file(test::mocapDir() / r, root / r);
            fs::permissions(
                root / r, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::add);
        }
    }
    fs::path db() const { return root / ".keypose"; }
};

int clipCount(const std::vector<ClipRow>& rows)
{
    return static_cast<int>(rows.size());
}

TEST_F(LibraryTest, IndexesEveryClipOfTheSharedFolderLikeAnalyzeDoes)
{
    // Every .bvh/.amc of the shared folder, found by walking it here.
    std::vector<std::string> all;
    for (const auto& e : fs::recursive_directory_iterator(test::mocapDir()))
        if (e.is_regular_file())
            all.push_back(fs::relative(e.path(), test::mocapDir()).generic_string());
    copyClips(all);
    const int clipFiles = static_cast<int>(std::count_if(all.begin(), all.end(),
        [](auto& p) { return p.ends_with(".bvh") || p.ends_with(".amc"); }));
    auto lib = Library::open(root.string());
    EXPECT_EQ(lib->location().dbDir, (root / ".keypose").string());
    EXPECT_FALSE(lib->location().fallback);
    int done = 0;
    IndexOptions options;
    options.jobs = 2;
    options.clipDone = [&](const ClipRow&) { ++done; };
    const IndexSummary s = lib->index(options);
    EXPECT_EQ(s.added, clipFiles);
    EXPECT_EQ(s.analysed, clipFiles);
    EXPECT_EQ(done, clipFiles);
    const auto rows = lib->clips();
    ASSERT_EQ(clipCount(rows), clipFiles);
    EXPECT_TRUE(std::is_sorted(
        rows.begin(), rows.end(), [](auto& a, auto& b) { return a.relPath < b.relPath; }));
    // Second path: the engine run directly on each file gives the same keyposes.
    for (const ClipRow& r : rows) {
        SCOPED_TRACE(r.relPath);
        const Clip clip = loadClip((root / r.relPath).string());
        EXPECT_EQ(r.frames, clip.motion.frameCount());
        EXPECT_EQ(r.joints, clip.skeleton.jointCount());
        EXPECT_EQ(r.format, r.relPath.ends_with(".amc") ? "asf-amc" : "bvh");
        if (!r.problem.empty())
            continue; // checked in the CLI test: the same clips fail in `keypose-cli analyze`
        const Analysis a = analyze(clip);
        EXPECT_EQ(r.keyposes, a.keyposes);
        EXPECT_EQ(r.layout, a.roles.scheme);
        const auto cached = lib->analysis(r.id);
        ASSERT_TRUE(cached);
        EXPECT_EQ(cached->keyposes, a.keyposes);
        EXPECT_EQ(cached->candidates.size(), a.candidates.size());
        EXPECT_EQ(cached->scales.size(), a.scales.size());
        EXPECT_EQ(cached->speed.size(), a.speed.size());
        EXPECT_DOUBLE_EQ(cached->speed.sum(), a.speed.sum());
        EXPECT_EQ(cached->roleJoints, a.roleJoints);
    }
}

TEST_F(LibraryTest, IndexesGltfFilesByTheirFirstAnimation)
{
    // ../shared/formats/gltf beside the mocap folder: a .glb, a .gltf with its .bin, and Fox.glb
    // (three animations: the library lists the first).
    const fs::path gltf = (test::mocapDir() / ".." / "formats" / "gltf").lexically_normal();
    if (!fs::exists(gltf / "Fox.glb")) {
        if (test::inCi())
            FAIL() << "missing " << gltf << " (CI=true)";
        GTEST_SKIP() << "missing " << gltf;
    }
    copyClips({ "bvh/07_01.bvh" });
    fs::create_directories(root / "gltf" / "RiggedFigure");
    for (const char* f : { "CesiumMan.glb", "Fox.glb", "RiggedFigure/RiggedFigure.gltf",
                           "RiggedFigure/RiggedFigure0.bin" })
        fs::copy_file(gltf / f, root / "gltf" / f);
    auto lib = Library::open(root.string());
    IndexOptions options;
    options.jobs = 1;
    const IndexSummary s = lib->index(options);
    EXPECT_EQ(s.added, 4);  // the .bin is not a clip
    const auto rows = lib->clips();
    ASSERT_EQ(clipCount(rows), 4);
    for (const ClipRow& r : rows) {
        SCOPED_TRACE(r.relPath);
        const bool isGltf = r.relPath.ends_with(".glb") || r.relPath.ends_with(".gltf");
        EXPECT_EQ(r.format, isGltf ? "gltf" : "bvh");
        const Clip clip = loadClip((root / r.relPath).string());
        EXPECT_EQ(r.frames, clip.motion.frameCount());
        EXPECT_EQ(r.joints, clip.skeleton.jointCount());
        if (!r.problem.empty())
            continue;
        EXPECT_EQ(r.keyposes, analyze(clip).keyposes);
    }
    // Fox.glb's row is its first animation, Survey: 83 keys at 24 fps (SOURCES.md).
    const auto fox = std::find_if(rows.begin(), rows.end(),
        [](const ClipRow& r) { return r.relPath == "gltf/Fox.glb"; });
    ASSERT_NE(fox, rows.end());
    EXPECT_EQ(fox->frames, 83);
    EXPECT_EQ(fox->joints, 24);
}

TEST_F(LibraryTest, ReindexingUnchangedAnalysesNothing)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    ASSERT_EQ(lib->index().analysed, 5);
    int done = 0;
    IndexOptions options;
    options.clipDone = [&](const ClipRow&) { ++done; };
    const IndexSummary s = Library::open(root.string())->index(options);
    EXPECT_EQ(s.analysed, 0);
    EXPECT_EQ(s.unchanged, 5);
    EXPECT_EQ(s.added + s.changed + s.moved + s.missing + s.failed, 0);
    EXPECT_EQ(done, 0);
    // A touched file (new time, same bytes) is hashed again and still unchanged.
    fs::last_write_time(
        root / kSmall[0], fs::last_write_time(root / kSmall[0]) + std::chrono::hours(1));
    const IndexSummary t = lib->index();
    EXPECT_EQ(t.analysed, 0);
    EXPECT_EQ(t.unchanged, 5);
}

TEST_F(LibraryTest, CancelledIndexingResumesWhereItStopped)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    std::atomic<bool> cancel{false};
    IndexOptions options;
    options.jobs = 1;
    options.cancel = &cancel;
    std::vector<std::string> first;
    options.clipDone = [&](const ClipRow& r) { first.push_back(r.relPath); };
    // Progress comes before each clip: cancel as the second one starts.
    std::vector<IndexProgress> progress;
    options.progress = [&](const IndexProgress& p) {
        progress.push_back(p);
        if (progress.size() == 2)
            cancel = true;
    };
    const IndexSummary s = lib->index(options);
    EXPECT_TRUE(s.cancelled);
    EXPECT_EQ(s.analysed, 1);
    EXPECT_EQ(first.size(), 1u);
    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.front().total, 5);
    EXPECT_FALSE(progress.front().current.empty());
    // The next run analyses exactly the clips the first did not finish.
    std::vector<std::string> second;
    IndexOptions again;
    again.clipDone = [&](const ClipRow& r) { second.push_back(r.relPath); };
    const IndexSummary t = lib->index(again);
    EXPECT_FALSE(t.cancelled);
    EXPECT_EQ(s.analysed + t.analysed, 5);
    for (const std::string& p : second)
        EXPECT_EQ(std::count(first.begin(), first.end(), p), 0) << p;
    for (const ClipRow& r : lib->clips())
        EXPECT_TRUE(r.analysed) << r.relPath;
}

// The clip without its last `n` frames: "Frames:" lowered and the rows dropped.
std::string trimBvh(const std::string& text, int n)
{
    std::istringstream in(text);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);)
        lines.push_back(l);
    while (!lines.empty() && lines.back().find_first_not_of(" \t\r") == std::string::npos)
        lines.pop_back();
    lines.resize(lines.size() - n);
    std::string out;
    for (std::string& l : lines) {
        if (l.rfind("Frames:", 0) == 0)
            l = "Frames: " + std::to_string(std::stoi(l.substr(7)) - n);
        out += l + "\n";
    }
    return out;
}

TEST_F(LibraryTest, ChangedContentReanalysesExactlyThatClipAndKeepsItsEdits)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    lib->index();
    const ClipRow before = *lib->files().clipByPath(kSmall[0]);
    KeyposeEdits e;
    e.overrides[10] = true;
    lib->files().setEdits(before.id, e);
    writeFile(root / kSmall[0], trimBvh(readFile(root / kSmall[0]), 17));
    std::vector<std::string> redone;
    IndexOptions options;
    options.clipDone = [&](const ClipRow& r) { redone.push_back(r.relPath); };
    const IndexSummary s = lib->index(options);
    EXPECT_EQ(s.changed, 1);
    EXPECT_EQ(s.unchanged, 4);
    EXPECT_EQ(s.analysed, 1);
    EXPECT_EQ(redone, std::vector<std::string> { kSmall[0] });
    const ClipRow after = *lib->files().clipByPath(kSmall[0]);
    EXPECT_EQ(after.id, before.id);
    EXPECT_EQ(after.frames, before.frames - 17);
    EXPECT_EQ(lib->edits(after.id), e);
}

TEST_F(LibraryTest, RenamedAndMovedFileKeepsItsIdAndEdits)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    lib->index();
    const ClipRow before = *lib->files().clipByPath(kSmall[0]);
    KeyposeEdits e;
    e.overrides[before.keyposes.front()] = false;
    e.overrides[3] = true;
    lib->files().setEdits(before.id, e);
    fs::create_directories(root / "walks" / "deeper");
    fs::rename(root / kSmall[0], root / "walks/deeper/renamed.bvh");
    const IndexSummary s = lib->index();
    EXPECT_EQ(s.moved, 1);
    EXPECT_EQ(s.added, 0);
    EXPECT_EQ(s.missing, 0);
    EXPECT_EQ(s.analysed, 0); // same content, same parameters: the cached result still holds
    EXPECT_FALSE(lib->files().clipByPath(kSmall[0]));
    const auto after = lib->files().clipByPath("walks/deeper/renamed.bvh");
    ASSERT_TRUE(after);
    EXPECT_EQ(after->id, before.id);
    EXPECT_EQ(lib->edits(after->id), e);
    EXPECT_EQ(after->keyposes, applyEdits(before.automatic, e));
}

TEST_F(LibraryTest, DeletedFileIsMarkedMissingAndKeepsEditsUntilForgotten)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    lib->index();
    const ClipRow row = *lib->files().clipByPath(kSmall[1]);
    KeyposeEdits e;
    e.overrides[7] = true;
    lib->files().setEdits(row.id, e);
    EXPECT_FALSE(lib->files().forget(row.id)); // still there
    fs::remove(root / kSmall[1]);
    const IndexSummary s = lib->index();
    EXPECT_EQ(s.missing, 1);
    EXPECT_EQ(s.unchanged, 4);
    const auto gone = lib->clip(row.id);
    ASSERT_TRUE(gone);
    EXPECT_TRUE(gone->missing);
    EXPECT_EQ(lib->edits(row.id), e);
    EXPECT_EQ(lib->index().missing, 1); // stays missing, counted again
    // Back again: the same clip, no longer missing, edits there.
    copyClips({ kSmall[1] });
    EXPECT_EQ(lib->index().missing, 0);
    EXPECT_FALSE(lib->clip(row.id)->missing);
    EXPECT_EQ(lib->edits(row.id), e);
    fs::remove(root / kSmall[1]);
    lib->index();
    EXPECT_TRUE(lib->files().forget(row.id));
    EXPECT_FALSE(lib->clip(row.id));
    EXPECT_TRUE(lib->edits(row.id).empty());
}

TEST_F(LibraryTest, BadFileIsListedWithItsErrorAndTheOthersAreIndexed)
{
    copyClips(kSmall);
    // A real clip cut in the middle of its hierarchy, and a text file with a clip's extension.
    writeFile(root / "bvh/cut.bvh", readFile(root / kSmall[0]).substr(0, 700));
    writeFile(root / "bvh/notes.bvh", "these are not motion data\n");
    auto lib = Library::open(root.string());
    const IndexSummary s = lib->index();
    EXPECT_EQ(s.added, 7);
    EXPECT_EQ(s.failed, 2);
    ASSERT_EQ(s.failures.size(), 2u);
    EXPECT_EQ(s.failures[0].first, "bvh/cut.bvh");
    EXPECT_EQ(s.failures[1].first, "bvh/notes.bvh");
    // "file:line:column: error: …", as the reader reports it.
    EXPECT_TRUE(
        std::regex_search(s.failures[0].second, std::regex("cut\\.bvh:\\d+(:\\d+)?: error: ")))
        << s.failures[0].second;
    int good = 0;
    for (const ClipRow& r : lib->clips()) {
        if (r.relPath == "bvh/cut.bvh" || r.relPath == "bvh/notes.bvh") {
            EXPECT_FALSE(r.analysed);
            EXPECT_FALSE(r.problem.empty());
        } else {
            good += r.analysed && r.problem.empty() && !r.keyposes.empty();
        }
    }
    EXPECT_EQ(good, 5);
    // Not retried until it changes, still reported.
    const IndexSummary again = lib->index();
    EXPECT_EQ(again.analysed, 0);
    EXPECT_EQ(again.failed, 2);
}

// Opening must throw LibraryError saying "damaged", and keep the damaged bytes aside.
void expectDamagedKeptAside(const fs::path& root, const fs::path& dbDir, const std::string& damaged)
{
    try {
        Library::open(root.string());
        ADD_FAILURE() << "a damaged library.db was opened";
    } catch (const LibraryError& e) {
        EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("library.db"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dbDir / "library.db"));
    int aside = 0;
    for (const auto& f : fs::directory_iterator(dbDir))
        if (f.path().filename().string().rfind("library.db.damaged-", 0) == 0
            && f.path().string().find("-wal") == std::string::npos
            && f.path().string().find("-shm") == std::string::npos) {
            if (readFile(f.path()) == damaged)
                ++aside;
        }
    EXPECT_EQ(aside, 1);
}

TEST_F(LibraryTest, TruncatedLibraryDatabaseIsAClearErrorAndKeptAside)
{
    copyClips(kSmall);
    {
        auto lib = Library::open(root.string());
        lib->index();
        KeyposeEdits e;
        e.overrides[1] = true;
        lib->files().setEdits(1, e);
    }
    const std::string whole = readFile(db() / "library.db");
    ASSERT_GT(whole.size(), 8192u);
    const std::string cut = whole.substr(0, whole.size() / 2);
    writeFile(db() / "library.db", cut);
    expectDamagedKeptAside(root, db(), cut);
    // The next open makes a new, empty library.
    EXPECT_TRUE(Library::open(root.string())->clips().empty());
    // Cut to nothing, with no WAL: a creation that never finished (older versions made the file
    // first; a disk full left it empty), made anew and not called damage (issue 14).
    for (const auto& f : fs::directory_iterator(db()))
        if (f.path().filename().string().find("damaged") != std::string::npos)
            fs::remove(f.path());
    writeFile(db() / "library.db", "");
    EXPECT_TRUE(Library::open(root.string())->clips().empty());
    for (const auto& f : fs::directory_iterator(db()))
        EXPECT_EQ(f.path().filename().string().find("damaged"), std::string::npos) << f.path();
}

TEST_F(LibraryTest, GarbageLibraryDatabaseIsAClearErrorAndKeptAside)
{
    copyClips(kSmall);
    Library::open(root.string())->index();
    std::string garbage(40000, '\0');
    for (size_t i = 0; i < garbage.size(); ++i)
        garbage[i] = static_cast<char>((i * 2654435761u) >> 13);
    writeFile(db() / "library.db", garbage);
    fs::remove(db() / "library.db-wal");
    expectDamagedKeptAside(root, db(), garbage);
}

TEST_F(LibraryTest, DeletedOrDamagedCacheIsRebuiltSilently)
{
    copyClips(kSmall);
    std::int64_t id = 0;
    KeyposeEdits e;
    {
        auto lib = Library::open(root.string());
        lib->index();
        id = lib->files().clipByPath(kSmall[2])->id;
        e.overrides[2] = true;
        lib->files().setEdits(id, e);
    }
    for (int round = 0; round < 2; ++round) {
        SCOPED_TRACE(round ? "garbage" : "deleted");
        fs::remove(db() / "cache.db-wal");
        fs::remove(db() / "cache.db-shm");
        if (round == 0)
            fs::remove(db() / "cache.db");
        else
            writeFile(db() / "cache.db", std::string(5000, 'x'));
        auto lib = Library::open(root.string());
        EXPECT_FALSE(lib->clip(id)->analysed);
        EXPECT_FALSE(lib->analysis(id));
        const IndexSummary s = lib->index();
        EXPECT_EQ(s.analysed, 5);
        EXPECT_EQ(s.unchanged, 5);
        EXPECT_TRUE(lib->clip(id)->analysed);
        EXPECT_EQ(lib->edits(id), e);
    }
    // A truncated cache (half of it) also counts as damaged.
    const std::string whole = readFile(db() / "cache.db");
    {
        auto lib = Library::open(root.string()); // checkpoint on close makes cache.db whole
    }
    const std::string full = readFile(db() / "cache.db");
    writeFile(db() / "cache.db", full.substr(0, full.size() / 2));
    fs::remove(db() / "cache.db-wal");
    auto lib = Library::open(root.string());
    EXPECT_EQ(lib->index().analysed, 5);
}

TEST_F(LibraryTest, OpensAVersion1DatabaseAndMigratesIt)
{
    copyClips(kSmall);
    fs::create_directories(db());
    const std::string hashOf07_01 = [&] {
        // Any hash: the clip's size/mtime below differ from the file's, so it is re-hashed.
        return std::string(32, '0');
    }();
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open((db() / "library.db").c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(raw, SqliteStore::libraryDdlV1(), nullptr, nullptr, nullptr), SQLITE_OK);
    const std::string insert
        = "INSERT INTO clips(id, rel_path, format, size, mtime_ns, content_hash) VALUES(42, '"
        + kSmall[0] + "', 'bvh', 1, 1, '" + hashOf07_01
        + "'); INSERT INTO edits(clip_id, frame, keypose) VALUES(42, 11, 1), (42, 56, 0);";
    ASSERT_EQ(sqlite3_exec(raw, insert.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(raw);

    auto lib = Library::open(root.string());
    const auto row = lib->clip(42);
    ASSERT_TRUE(row);
    EXPECT_EQ(row->relPath, kSmall[0]);
    EXPECT_EQ(row->note, "");
    KeyposeEdits expected;
    expected.overrides = { { 11, true }, { 56, false } };
    EXPECT_EQ(lib->edits(42), expected);
    const IndexSummary s = lib->index();
    EXPECT_EQ(s.changed, 1); // new content hash, same clip
    EXPECT_EQ(s.added, 4);
    lib->setNote(42, "heel strikes");
    lib->settings().setLibraryParams(Params {});
    EXPECT_EQ(lib->clip(42)->note, "heel strikes");
    EXPECT_EQ(lib->clip(42)->keyposes, applyEdits(lib->clip(42)->automatic, expected));
    lib.reset();
    ASSERT_EQ(sqlite3_open((db() / "library.db").c_str(), &raw), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(raw, "PRAGMA user_version", -1, &st, nullptr);
    ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_int(st, 0), SqliteStore::kLibraryVersion);
    sqlite3_finalize(st);
    sqlite3_close(raw);
}

TEST_F(LibraryTest, ParametersPerLibraryAndPerClipAreStoredWithEachResult)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    lib->index();
    Params p;
    p.k = 1.5;
    lib->settings().setLibraryParams(p);
    EXPECT_EQ(lib->settings().libraryParams().k, 1.5);
    const std::int64_t id = lib->files().clipByPath(kSmall[0])->id;
    lib->settings().setClipOverrides(id, { { "fmin", "0.5" } });
    EXPECT_EQ(lib->clipParams(id).fmin, 0.5);
    EXPECT_EQ(lib->clipParams(id).k, 1.5);
    EXPECT_THROW(lib->settings().setClipOverrides(id, { { "nonsense", "1" } }), AnalysisError);
    EXPECT_FALSE(lib->analysis(id)); // stale: the parameters changed
    EXPECT_EQ(lib->index().analysed, 5);
    const auto a = lib->analysis(id);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->params.k, 1.5);
    EXPECT_EQ(a->params.fmin, 0.5);
    Params direct = p;
    direct.fmin = 0.5;
    EXPECT_EQ(a->keyposes, analyze(loadClip((root / kSmall[0]).string()), direct).keyposes);
    EXPECT_EQ(lib->index().analysed, 0);
}

// Issue 10: a role mapping set for a skeleton applies library-wide — to every clip with that
// skeleton and to no other — and setting it re-analyses; an unchanged mapping does not.
TEST_F(LibraryTest, RoleMappingForASkeletonAppliesToEveryClipOfItLibraryWide)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    ASSERT_EQ(lib->index().analysed, 5);
    const std::map<std::string, std::string> mapping { { "LFinger", "lMid1" },
        { "RFinger", "rMid1" } };
    const Clip first = loadClip((root / "bvh/07_01.bvh").string());
    lib->roleMappings()->remember(skeletonSignature(first.skeleton), mapping);

    EXPECT_EQ(lib->index().analysed, 5); // the mapping file changed: every result is stale
    const int finger = static_cast<int>(Role::LFinger);
    for (const char* rel : { "bvh/07_01.bvh", "bvh/07_02.bvh" }) {
        const auto a = lib->analysis(lib->files().clipByPath(rel)->id);
        ASSERT_TRUE(a) << rel;
        EXPECT_EQ(a->roleJoints[finger], "lMid1") << rel;
        Params direct;
        direct.roleMap = mapping;
        EXPECT_EQ(a->keyposes, analyze(loadClip((root / rel).string()), direct).keyposes) << rel;
    }
    // Another skeleton (CMU MotionBuilder names, Bandai Namco) keeps its own roles.
    for (const std::string& rel : { std::string("bvh/05_20.bvh"), kSmall[5] }) {
        const auto a = lib->analysis(lib->files().clipByPath(rel)->id);
        ASSERT_TRUE(a) << rel;
        EXPECT_EQ(a->roleJoints, analyze(loadClip((root / rel).string())).roleJoints) << rel;
    }
    EXPECT_EQ(lib->index().analysed, 0);
}

TEST_F(LibraryTest, SidecarEditsAreImportedAndCanBeExported)
{
    copyClips(kSmall);
    KeyposeEdits e;
    e.overrides = { { 4, true }, { 9, true } };
    saveEdits(sidecarPath((root / kSmall[2]).string()), "07_02.bvh", e);
    auto lib = Library::open(root.string());
    lib->index();
    const ClipRow row = *lib->files().clipByPath(kSmall[2]);
    EXPECT_EQ(lib->edits(row.id), e);
    EXPECT_TRUE(row.edited);
    const fs::path out = tmp.path / "out.keypose.json";
    lib->files().exportEdits(row.id, out.string());
    EXPECT_EQ(loadEdits(out.string()), e);
}

TEST_F(LibraryTest, ThumbnailsAreCachedPerClipFrameAndSize)
{
    copyClips({ kSmall[0] });
    auto lib = Library::open(root.string());
    lib->index();
    const std::vector<unsigned char> png = { 0x89, 'P', 'N', 'G', 0, 1, 2 };
    lib->thumbnails().storeThumbnail(1, 56, 160, png);
    EXPECT_EQ(lib->thumbnails().thumbnail(1, 56, 160), png);
    EXPECT_FALSE(lib->thumbnails().thumbnail(1, 56, 320));
    EXPECT_FALSE(lib->thumbnails().thumbnail(1, 57, 160));
}

TEST_F(LibraryTest, ReadOnlyFolderFallsBackToThePerUserFolder)
{
    // As root every folder is writable (access() says yes): checked here with a path whose
    // parent does not exist, and for real as an unprivileged user in the CLI test.
    const Location loc = locate("/proc/self", "");
    EXPECT_TRUE(loc.fallback);
    setenv("XDG_DATA_HOME", (tmp.path / "xdg").c_str(), 1);
    const Location again = locate("/proc/self", "");
    EXPECT_EQ(again.dbDir.rfind((tmp.path / "xdg/keypose/libraries/").string(), 0), 0u)
        << again.dbDir;
    EXPECT_EQ(fs::path(again.dbDir).filename().string().size(), 16u);
    unsetenv("XDG_DATA_HOME");
    EXPECT_EQ(locate(root.string(), (tmp.path / "elsewhere").string()).dbDir,
        (tmp.path / "elsewhere").string());
}

// ---- pose descriptors and search ----

TEST(PoseDescriptor, IgnoresFacingPositionAndScaleButNotThePose)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", path);
    const Clip clip = loadClip(path.string());
    const RoleMap roles = findRoles(clip.skeleton);
    Pose pose;
    computePose(clip.skeleton, clip.motion.values.row(40).data(), pose);
    const double height = restBodyHeight(clip.skeleton, roles);
    const Descriptor d = poseDescriptor(pose, roles, height);
    // The same pose turned 73° about the vertical, moved and twice as large (height doubled).
    Pose moved = pose;
    const Eigen::Matrix3d turn
        = Eigen::AngleAxisd(73 * M_PI / 180, Eigen::Vector3d::UnitY()).matrix();
    for (auto& p : moved.positions)
        p = 2.0 * (turn * p) + Eigen::Vector3d(300, 4, -120);
    const Descriptor dm = poseDescriptor(moved, roles, 2 * height);
    EXPECT_LT(descriptorDistance(d.data(), dm.data()), 1e-5);
    // Hand-worked: the head is above the root by about a third of the body height (0.35–0.45
    // for a standing adult, the pelvis at about 0.53 of the height).
    const int head = 3 * static_cast<int>(Role::Head);
    EXPECT_GT(d[head + 1], 0.2);
    EXPECT_LT(d[head + 1], 0.5);
    // Another frame of the walk is another pose.
    Pose later;
    computePose(clip.skeleton, clip.motion.values.row(100).data(), later);
    EXPECT_GT(descriptorDistance(d.data(), poseDescriptor(later, roles, height).data()), 0.01);
    // Mirroring twice is the identity; mirroring a pose that is not symmetric changes it.
    EXPECT_EQ(mirrored(mirrored(d)), d);
    EXPECT_GT(descriptorDistance(d.data(), mirrored(d).data()), 0.01);
}

// A BVH text rewritten line by line: joint names, offsets and channels by the given functions;
// `channel` renames a channel and says whether its motion column is negated.
struct BvhRewrite {
    std::function<std::string(const std::string&)> name = [](const std::string& n) { return n; };
    std::function<Eigen::Vector3d(const Eigen::Vector3d&)> offset;
    std::function<std::pair<std::string, bool>(const std::string&)> channel;
};

std::string rewriteBvh(const std::string& text, const BvhRewrite& how)
{
    std::istringstream in(text);
    std::string out;
    std::vector<bool> negate; // per channel column
    bool motion = false;
    int header = 0;
    for (std::string line; std::getline(in, line);) {
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        std::istringstream words(line);
        std::string w;
        words >> w;
        const std::string indent = line.substr(0, line.find_first_not_of(" \t"));
        if (!motion) {
            if (w == "MOTION")
                motion = true;
            if (w == "JOINT" || w == "ROOT") {
                std::string name;
                words >> name;
                line = indent + w + " " + how.name(name);
            } else if (w == "OFFSET") {
                Eigen::Vector3d o;
                words >> o.x() >> o.y() >> o.z();
                const Eigen::Vector3d n = how.offset(o);
                line = indent + "OFFSET " + std::to_string(n.x()) + " " + std::to_string(n.y()) + " "
                    + std::to_string(n.z());
            } else if (w == "CHANNELS") {
                int n;
                words >> n;
                line = indent + "CHANNELS " + std::to_string(n);
                for (std::string c; words >> c;) {
                    const auto [renamed, neg] = how.channel(c);
                    negate.push_back(neg);
                    line += " " + renamed;
                }
            }
        } else if (header < 2) {
            header += w == "Frames:" || w == "Frame";
        } else if (!w.empty()) {
            std::istringstream values(line);
            std::string row;
            double v;
            for (size_t c = 0; values >> v; ++c)
                row += (c ? " " : "") + std::to_string(c < negate.size() && negate[c] ? -v : v);
            line = row;
        }
        out += line + "\n";
    }
    return out;
}

// The clip mirrored left↔right: X offsets and X positions negated, Y and Z rotations negated
// (M·R·M for M = diag(−1, 1, 1)), Left/Right names swapped.
std::string mirrorBvh(const std::string& text)
{
    BvhRewrite how;
    how.name = [](std::string n) {
        const std::string a = std::regex_replace(n, std::regex("Left"), "\x01");
        std::string b = std::regex_replace(a, std::regex("Right"), "Left");
        b = std::regex_replace(b, std::regex("\x01"), "Right");
        if (b.size() > 1 && (b[0] == 'L' || b[0] == 'R')
            && std::isupper(static_cast<unsigned char>(b[1])))
            b[0] = b[0] == 'L' ? 'R' : 'L';
        return b;
    };
    how.offset = [](const Eigen::Vector3d& o) { return Eigen::Vector3d(-o.x(), o.y(), o.z()); };
    how.channel = [](const std::string& c) {
        return std::pair(c, c == "Xposition" || c == "Yrotation" || c == "Zrotation");
    };
    return rewriteBvh(text, how);
}

TEST_F(LibraryTest, SimilarPosesOwnPoseFirstAndMirroredClipWithMirror)
{
    copyClips(kSmall);
    const std::string original = readFile(root / "bvh/05_20.bvh");
    writeFile(root / "bvh/05_20_mirrored.bvh", mirrorBvh(original));
    auto lib = Library::open(root.string());
    const IndexSummary s = lib->index();
    ASSERT_EQ(s.failed, 0) << s.failures[0].second;
    // Every keypose of every clip, whatever its layout, finds itself first at distance 0.
    int checked = 0;
    for (const ClipRow& r : lib->clips())
        for (int f : r.keyposes) {
            const auto m = lib->poses().similar(r.id, f, 3);
            ASSERT_FALSE(m.empty());
            EXPECT_NEAR(m[0].distance, 0.0, 1e-9) << r.relPath << ":" << f;
            const bool self = m[0].clip == r.id && m[0].frame == f;
            const bool twin = m.size() > 1 && m[1].distance < 1e-9; // an identical pose elsewhere
            EXPECT_TRUE(self || twin) << r.relPath << ":" << f;
            ++checked;
        }
    EXPECT_GT(checked, 20);

    const ClipRow orig = *lib->files().clipByPath("bvh/05_20.bvh");
    const ClipRow mirror = *lib->files().clipByPath("bvh/05_20_mirrored.bvh");
    // Speed is the same in a mirror: the same keyposes.
    ASSERT_EQ(mirror.keyposes, orig.keyposes);
    int better = 0;
    for (int f : orig.keyposes) {
        auto rank = [&](const std::vector<Library::Match>& ms) {
            for (size_t i = 0; i < ms.size(); ++i)
                if (ms[i].clip == mirror.id && ms[i].frame == f)
                    return std::pair<int, Library::Match>(static_cast<int>(i), ms[i]);
            return std::pair<int, Library::Match>(-1, {});
        };
        const auto with = rank(lib->poses().similar(orig.id, f, 1000, true));
        const auto without = rank(lib->poses().similar(orig.id, f, 1000, false));
        ASSERT_GE(with.first, 0);
        EXPECT_LE(with.first, 1) << "frame " << f; // itself and its mirror image come first
        EXPECT_TRUE(with.second.mirrored);
        EXPECT_LT(with.second.distance, 1e-3); // text round trip of 6 decimals
        ASSERT_GE(without.first, 0);
        better += without.second.distance > 10 * with.second.distance + 1e-3;
    }
    EXPECT_GE(better, static_cast<int>(orig.keyposes.size()) - 1);
}

TEST_F(LibraryTest, SimilarForAFrameThatIsNotStoredReadsTheClip)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    lib->index();
    const ClipRow r = *lib->files().clipByPath(kSmall[0]);
    const int f = r.keyposes[1] + 1; // next to a keypose: the nearest is that keypose or its twin
    const auto m = lib->poses().similar(r.id, f, 5);
    ASSERT_FALSE(m.empty());
    EXPECT_GT(m[0].distance, 0);
    EXPECT_LT(m[0].distance, 0.02);
    EXPECT_THROW(lib->poses().similar(r.id, 1 << 24, 5), LibraryError);
}


// The clip turned Z up: world p → (x, −z, y). Offsets map the same way; position channels
// Y → Z and Z → −Y; rotations are conjugated, Ry(b) → Rz(b) and Rz(c) → Ry(−c).
std::string zUpBvh(const std::string& text)
{
    BvhRewrite how;
    how.offset = [](const Eigen::Vector3d& o) { return Eigen::Vector3d(o.x(), -o.z(), o.y()); };
    how.channel = [](const std::string& c) -> std::pair<std::string, bool> {
        if (c == "Yposition")
            return { "Zposition", false };
        if (c == "Zposition")
            return { "Yposition", true };
        if (c == "Yrotation")
            return { "Zrotation", false };
        if (c == "Zrotation")
            return { "Yrotation", true };
        return { c, false };
    };
    return rewriteBvh(text, how);
}

TEST_F(LibraryTest, SimilarPosesAreTheSameForAZUpCopyOfAClip)
{
    copyClips({ "bvh/07_01.bvh" });
    writeFile(root / "bvh/07_01_zup.bvh", zUpBvh(readFile(root / "bvh/07_01.bvh")));
    auto lib = Library::open(root.string());
    const IndexSummary s = lib->index();
    ASSERT_EQ(s.failed, 0) << s.failures[0].second;
    const ClipRow orig = *lib->files().clipByPath("bvh/07_01.bvh");
    const ClipRow zup = *lib->files().clipByPath("bvh/07_01_zup.bvh");
    ASSERT_EQ(lib->analysis(zup.id)->roles.up.axis, 2); // the copy really is Z up
    ASSERT_FALSE(orig.keyposes.empty());
    for (int f : orig.keyposes) {
        // The Z-up copy's pose at the same frame is the same pose: found at (almost) distance 0
        // among the two nearest (the pose itself is the other).
        const auto m = lib->poses().similar(orig.id, f, 2);
        ASSERT_EQ(m.size(), 2u);
        bool found = false;
        for (const auto& x : m)
            if (x.clip == zup.id && x.frame == f) {
                found = true;
                EXPECT_LT(x.distance, 1e-3) << "frame " << f; // 6-decimal text round trip
            }
        EXPECT_TRUE(found) << "frame " << f;
    }
}

TEST_F(LibraryTest, AKeyposeAddedByHandAtAnyFrameIsSearchedToo)
{
    copyClips(kSmall);
    auto lib = Library::open(root.string());
    lib->index();
    const ClipRow r = *lib->files().clipByPath(kSmall[0]);
    const Analysis a = *lib->analysis(r.id);
    // A frame that is neither a keypose nor a candidate (no descriptor was stored for it).
    std::set<int> stored(a.keyposes.begin(), a.keyposes.end());
    for (const Candidate& c : a.candidates)
        stored.insert(c.frame);
    int added = -1;
    for (int f = a.firstFrame + 10; f < a.lastFrame; ++f)
        if (!stored.count(f) && !stored.count(f - 1) && !stored.count(f + 1)) {
            added = f;
            break;
        }
    ASSERT_GE(added, 0);
    KeyposeEdits edits;
    edits.overrides[added] = true;
    lib->files().setEdits(r.id, edits);
    auto contains = [&](const std::vector<Library::Match>& ms) {
        for (const auto& m : ms)
            if (m.clip == r.id && m.frame == added)
                return true;
        return false;
    };
    // Its own pose finds it first; another clip's keypose finds it among every keypose.
    const auto self = lib->poses().similar(r.id, added, 1);
    ASSERT_EQ(self.size(), 1u);
    EXPECT_EQ(self[0].frame, added);
    EXPECT_NEAR(self[0].distance, 0.0, 1e-9);
    const ClipRow other = *lib->files().clipByPath(kSmall[2]);
    EXPECT_TRUE(contains(lib->poses().similar(other.id, other.keyposes[0], 100000)));
    // A second library object (another process) finds it too; a removed edit drops it.
    {
        auto again = Library::open(root.string());
        EXPECT_TRUE(contains(again->poses().similar(other.id, other.keyposes[0], 100000)));
    }
    lib->files().setEdits(r.id, {});
    EXPECT_FALSE(contains(lib->poses().similar(other.id, other.keyposes[0], 100000)));
    // Re-indexing from scratch (cache deleted) stores it at index time, with the edit back.
    lib->files().setEdits(r.id, edits);
    lib.reset();
    fs::remove(db() / "cache.db");
    lib = Library::open(root.string());
    lib->index();
    { // read cache.db itself, before any search could add it
        sqlite3* cache = nullptr;
        ASSERT_EQ(sqlite3_open_v2((db() / "cache.db").c_str(), &cache, SQLITE_OPEN_READONLY,
                      nullptr),
            SQLITE_OK);
        sqlite3_stmt* st = nullptr;
        ASSERT_EQ(sqlite3_prepare_v2(cache, "SELECT frames FROM descriptors WHERE clip_id = ?1",
                      -1, &st, nullptr),
            SQLITE_OK);
        sqlite3_bind_int64(st, 1, r.id);
        ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
        const int* frames = static_cast<const int*>(sqlite3_column_blob(st, 0));
        const int n = sqlite3_column_bytes(st, 0) / static_cast<int>(sizeof(int));
        EXPECT_TRUE(std::find(frames, frames + n, added) != frames + n);
        sqlite3_finalize(st);
        sqlite3_close(cache);
    }
    EXPECT_TRUE(contains(lib->poses().similar(other.id, other.keyposes[0], 100000)));
}
// Issue 17: leave out the query's clip, one match per clip, a count, a filter. Hand-worked on
// real clips: 05_20 copied byte for byte is a second clip whose every keypose is the query's
// own pose at distance 0; the rest is checked against the full ranking filtered by hand.
TEST_F(LibraryTest, SimilarOptionsExcludeTheQueryClipKeepTheBestPerClipAndCount)
{
    copyClips(kSmall);
    fs::copy_file(root / "bvh/05_20.bvh", root / "bvh/05_20_copy.bvh");
    auto lib = Library::open(root.string());
    ASSERT_EQ(lib->index().failed, 0);
    const ClipRow q = *lib->files().clipByPath("bvh/05_20.bvh");
    const ClipRow copy = *lib->files().clipByPath("bvh/05_20_copy.bvh");
    ASSERT_EQ(copy.keyposes, q.keyposes);
    ASSERT_GE(q.keyposes.size(), 3u);
    const int f = q.keyposes[1];
    int searchable = 0; // clips with keyposes (every layout of kSmall is human)
    for (const ClipRow& r : lib->clips())
        searchable += !r.keyposes.empty();
    ASSERT_EQ(searchable, 6); // kSmall's five clips (07.asf is the 07_02.amc's skeleton) + copy

    // Without options: the query's own clip gives one match per keypose, the copy as many.
    const auto all = lib->poses().similar(q.id, f, 100000, false);
    auto from = [](const std::vector<Library::Match>& ms, std::int64_t id) {
        return std::count_if(ms.begin(), ms.end(), [&](const auto& m) { return m.clip == id; });
    };
    EXPECT_EQ(from(all, q.id), static_cast<long>(q.keyposes.size()));

    Library::SimilarOptions o;
    o.top = 100000;
    o.excludeQueryClip = true;
    const auto excluded = lib->poses().similar(q.id, f, o);
    EXPECT_EQ(from(excluded, q.id), 0);
    EXPECT_EQ(excluded.size(), all.size() - q.keyposes.size());
    ASSERT_FALSE(excluded.empty());
    EXPECT_EQ(excluded[0].clip, copy.id); // the copy's same frame, exactly the same pose
    EXPECT_EQ(excluded[0].frame, f);
    EXPECT_NEAR(excluded[0].distance, 0.0, 1e-9);

    o.bestPerClip = true;
    const auto best = lib->poses().similar(q.id, f, o);
    EXPECT_EQ(static_cast<int>(best.size()), searchable - 1); // one per clip, the query's out
    // Each is that clip's minimum in the full ranking (the second path).
    for (const auto& m : best) {
        double minimum = 1e300;
        for (const auto& a : all)
            if (a.clip == m.clip)
                minimum = std::min(minimum, a.distance);
        EXPECT_EQ(m.distance, minimum);
        EXPECT_NE(m.clip, q.id);
    }
    for (size_t i = 1; i < best.size(); ++i)
        EXPECT_LE(best[i - 1].distance, best[i].distance);

    // The count: the first N of the same list.
    o.top = 3;
    const auto three = lib->poses().similar(q.id, f, o);
    ASSERT_EQ(three.size(), 3u);
    for (size_t i = 0; i < 3; ++i)
        EXPECT_EQ(three[i].clip, best[i].clip);

    // A filter (the window's): only the BVH clips under bvh/, asked once per clip.
    std::map<std::int64_t, std::string> path;
    for (const ClipRow& r : lib->clips())
        path[r.id] = r.relPath;
    std::map<std::int64_t, int> asked;
    o.top = 100000;
    o.bestPerClip = false;
    o.excludeQueryClip = false;
    o.accept = [&](std::int64_t id) {
        ++asked[id];
        return path[id].rfind("bvh/", 0) == 0;
    };
    const auto filtered = lib->poses().similar(q.id, f, o);
    std::vector<Library::Match> byHand;
    for (const auto& a : all)
        if (path[a.clip].rfind("bvh/", 0) == 0)
            byHand.push_back(a);
    ASSERT_EQ(filtered.size(), byHand.size());
    for (size_t i = 0; i < byHand.size(); ++i) {
        EXPECT_EQ(filtered[i].clip, byHand[i].clip);
        EXPECT_EQ(filtered[i].frame, byHand[i].frame);
    }
    for (const auto& [id, n] : asked)
        EXPECT_EQ(n, 1) << path[id];
}

TEST_F(LibraryTest, PreparedSearchGivesTheSameAnswers)
{
    copyClips(kSmall);
    Library::open(root.string())->index();
    auto cold = Library::open(root.string());
    auto prepared = Library::open(root.string());
    EXPECT_FALSE(prepared->poses().searchPrepared());
    prepared->poses().prepareSearch();
    EXPECT_TRUE(prepared->poses().searchPrepared());
    for (const ClipRow& r : cold->clips())
        for (int f : r.keyposes) {
            const auto a = cold->poses().similar(r.id, f, 10, true);
            const auto b = prepared->poses().similar(r.id, f, 10, true);
            ASSERT_EQ(a.size(), b.size());
            for (size_t i = 0; i < a.size(); ++i) {
                EXPECT_EQ(a[i].clip, b[i].clip);
                EXPECT_EQ(a[i].frame, b[i].frame);
                EXPECT_EQ(a[i].distance, b[i].distance);
            }
        }
    EXPECT_TRUE(prepared->poses().searchPrepared());
}

} // namespace
} // namespace keypose::library
