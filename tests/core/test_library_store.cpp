// library.db and cache.db under concurrent use and faults (issue 14): single-frame edits, the
// user-data stamp, schema 4, busy and foreign databases, corruption set aside under a unique
// name, a damaged cache rebuilt. Temporary copies of the shared clips; nothing is kept.
#include "core/kinematics/role_mapping_store.h"
#include "core/library/library.h"
#include "core/library/sqlite_store.h"
#include "test_support.h"

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sqlite3.h>
#include <thread>
#include <unistd.h>

namespace keypose::library {
namespace {

namespace fs = std::filesystem;
using test::readFile;

using test::writeFile;

using test::TempDir;

const std::vector<std::string> kClips = { "bvh/07_01.bvh", "bvh/05_20.bvh" };

// A raw SQLite connection for the tests' own reads and writes (an independent view).
struct Raw {
    sqlite3* db = nullptr;
    explicit Raw(const fs::path& p, int flags = SQLITE_OPEN_READWRITE)
    {
        if (sqlite3_open_v2(p.c_str(), &db, flags, nullptr) != SQLITE_OK)
            ADD_FAILURE() << "cannot open " << p;
        sqlite3_busy_timeout(db, 10000);
    }
    ~Raw() { sqlite3_close_v2(db); }
    int exec(const std::string& sql) { return sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr); }
    std::vector<std::vector<std::string>> rows(const std::string& sql)
    {
        std::vector<std::vector<std::string>> out;
        sqlite3_stmt* st = nullptr;
        if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
            ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db);
            return out;
        }
        while (sqlite3_step(st) == SQLITE_ROW) {
            std::vector<std::string> r;
            for (int c = 0; c < sqlite3_column_count(st); ++c) {
                const auto* t = sqlite3_column_text(st, c);
                r.push_back(t ? reinterpret_cast<const char*>(t) : "");
            }
            out.push_back(r);
        }
        sqlite3_finalize(st);
        return out;
    }
    std::string one(const std::string& sql)
    {
        const auto r = rows(sql);
        return r.empty() || r[0].empty() ? "" : r[0][0];
    }
};

class StoreTest : public ::testing::Test {
protected:
    TempDir tmp;
    fs::path root;

    void SetUp() override
    {
        if (!fs::exists(test::mocapDir() / kClips[0])) {
            if (test::inCi())
                FAIL() << "missing real clips in " << test::mocapDir() << " (CI=true)";
            GTEST_SKIP() << "missing real clips in " << test::mocapDir();
        }
        root = tmp.path / "lib";
        for (const std::string& r : kClips) {
            fs::create_directories((root / r).parent_path());
            fs::copy_file(test::mocapDir() / r, root / r);
            fs::permissions(root / r, fs::perms::owner_read | fs::perms::owner_write,
                fs::perm_options::add);
        }
    }
    fs::path db() const { return root / ".keypose"; }
    // Files in the database folder whose name contains `part`.
    std::vector<std::string> filesWith(const std::string& part) const
    {
        std::vector<std::string> out;
        for (const auto& f : fs::directory_iterator(db()))
            if (f.path().filename().string().find(part) != std::string::npos)
                out.push_back(f.path().filename().string());
        std::sort(out.begin(), out.end());
        return out;
    }
};

TEST_F(StoreTest, SetOverrideAndChangeOverridesStoreExactlyTheseFrames)
{
    auto lib = Library::open(root.string());
    lib->index();
    const std::int64_t id = lib->files().clipByPath(kClips[0])->id;
    KeyposeEdits start;
    start.overrides = { { 5, true }, { 9, false } };
    lib->files().setEdits(id, start);
    const auto before = std::chrono::system_clock::now();
    lib->setOverride(id, 12, true);
    lib->setOverride(id, 5, std::nullopt);
    lib->setOverride(id, 9, true);
    lib->changeOverrides(id, { { 20, false }, { 12, std::nullopt }, { 30, true } });
    const auto after = std::chrono::system_clock::now();
    // By hand: {5+, 9-} → +12 → 5 automatic → 9+ → 20-, 12 automatic, 30+.
    KeyposeEdits expected;
    expected.overrides = { { 9, true }, { 20, false }, { 30, true } };
    EXPECT_EQ(lib->edits(id), expected);
    // A second object (another window, another process) writing other frames in between:
    // nothing of either is lost, unlike reading the set and writing it back.
    auto other = Library::open(root.string());
    other->setOverride(id, 40, true);
    lib->setOverride(id, 41, false);
    expected.overrides[40] = true;
    expected.overrides[41] = false;
    EXPECT_EQ(other->edits(id), expected);
    lib->resetEdits(id);
    EXPECT_TRUE(other->edits(id).empty());
    lib->changeOverrides(id, { { 7, true } });
    // Each row carries the time of its change (ms since 1970 UTC).
    lib.reset();
    other.reset();
    Raw raw(db() / "library.db");
    const std::int64_t at = std::stoll(raw.one("SELECT changed_at FROM edits WHERE frame = 7"));
    const auto ms = [](auto t) {
        return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
    };
    EXPECT_GE(at, ms(before));
    EXPECT_LE(at, ms(std::chrono::system_clock::now()));
    (void)after;
    EXPECT_THROW(Library::open(root.string())->setOverride(999, 1, true), LibraryError);
}

TEST_F(StoreTest, UserDataStampChangesForWritesOfAnotherLibraryObject)
{
    auto lib = Library::open(root.string());
    lib->index();
    const std::int64_t id = lib->files().clipByPath(kClips[0])->id;
    auto other = Library::open(root.string()); // its own connection, as another process
    std::uint64_t stamp = lib->userDataStamp();
    EXPECT_EQ(lib->userDataStamp(), stamp); // nothing written: the same
    // Cache writes are not user data.
    other->thumbnails().storeThumbnail(id, 0, 64, { 1, 2, 3 });
    EXPECT_EQ(lib->userDataStamp(), stamp);
    const std::vector<std::function<void()>> writes = {
        [&] { other->setOverride(id, 3, true); },
        [&] { other->setOverride(id, 3, false); },
        [&] { other->changeOverrides(id, { { 3, std::nullopt } }); },
        [&] { other->setNote(id, "a note"); },
        [&] { other->settings().setLibraryParam("k", "1.25"); },
        [&] { other->changeTruthMarks(id, { 10, 50 }, {}); },
        [&] { other->settings().setClipOverrides(id, { { "fc", "5" } }); },
        [&] { other->roleMappings()->remember("0123456789abcdef", { { "head", "Head" } }); },
    };
    for (size_t i = 0; i < writes.size(); ++i) {
        SCOPED_TRACE("write " + std::to_string(i));
        writes[i]();
        const std::uint64_t now = lib->userDataStamp();
        EXPECT_NE(now, stamp);
        stamp = now;
    }
}

// The window polls the stamp to merge outside changes; its own saves must not look like one
// (it re-read every clip row after each of its own toggles).
TEST_F(StoreTest, UserDataStampIgnoresTheLibrarysOwnWrites)
{
    auto lib = Library::open(root.string());
    lib->index();
    const std::int64_t id = lib->files().clipByPath(kClips[0])->id;
    auto other = Library::open(root.string());
    const std::uint64_t stamp = lib->userDataStamp();
    lib->setOverride(id, 3, true);
    lib->changeOverrides(id, { { 4, true }, { 3, std::nullopt } });
    lib->setNote(id, "mine");
    lib->changeTruthMarks(id, { 10, 50 }, {});
    lib->settings().setLibraryParam("k", "1.5");
    EXPECT_EQ(lib->userDataStamp(), stamp);
    // Another's write between two own ones still shows, and stays shown after more own ones.
    other->setOverride(id, 9, true);
    lib->setOverride(id, 5, true);
    const std::uint64_t moved = lib->userDataStamp();
    EXPECT_NE(moved, stamp);
    lib->setOverride(id, 6, true);
    EXPECT_EQ(lib->userDataStamp(), moved);
    // The other Library sees all of this Library's writes.
    const std::uint64_t seen = other->userDataStamp();
    lib->setOverride(id, 7, false);
    EXPECT_NE(other->userDataStamp(), seen);
}

TEST_F(StoreTest, ChangeTruthMarksKeepsMarksOfAnotherWriter)
{
    auto a = Library::open(root.string());
    a->index();
    const std::int64_t id = a->files().clipByPath(kClips[0])->id;
    auto b = Library::open(root.string());
    GroundTruth t;
    t.clip = "07_01.bvh";
    t.frames = { 10, 40, 70 };
    t.category = "walk";
    t.madeBy = "a test";
    a->setTruth(id, t);
    a->changeTruthMarks(id, { 25 }, { 40 });
    b->changeTruthMarks(id, { 90, 10 }, {});
    const auto stored = a->truth(id);
    ASSERT_TRUE(stored);
    EXPECT_EQ(stored->frames, (std::vector<int> { 10, 25, 70, 90 }));
    EXPECT_EQ(stored->category, "walk");
    // A clip with no truth yet gets one naming it.
    const std::int64_t id2 = a->files().clipByPath(kClips[1])->id;
    b->changeTruthMarks(id2, { 4, 8 }, {});
    EXPECT_EQ(a->truth(id2)->frames, (std::vector<int> { 4, 8 }));
    EXPECT_EQ(a->truth(id2)->clip, "05_20.bvh");
}

TEST_F(StoreTest, SetLibraryParamChangesOneRowAndKeepsAnotherWritersParameter)
{
    auto a = Library::open(root.string());
    auto b = Library::open(root.string());
    a->settings().setLibraryParam("k", "1.5");
    b->settings().setLibraryParam("fc", "4");
    EXPECT_EQ(a->settings().libraryParams().k, 1.5);
    EXPECT_EQ(a->settings().libraryParams().fc, 4);
    EXPECT_THROW(a->settings().setLibraryParam("no_such_param", "1"), std::exception);
    // A clip's override the same way: one row each, another writer's kept.
    a->index();
    const std::int64_t id = a->files().clipByPath(kClips[0])->id;
    a->settings().setClipParam(id, "k", "2.5");
    b->settings().setClipParam(id, "fmax", "6");
    EXPECT_EQ(a->clipParams(id).k, 2.5);
    EXPECT_EQ(a->clipParams(id).fmax, 6);
    b->settings().setClipParam(id, "k", std::nullopt);
    EXPECT_EQ(a->clipParams(id).k, 1.5); // back to the library's
    EXPECT_EQ(a->clipParams(id).fmax, 6);
    Raw raw(db() / "library.db");
    EXPECT_EQ(raw.one("SELECT count(*) FROM library_params"), "2");
    EXPECT_EQ(raw.one("SELECT count(*) FROM clip_params"), "1");
}

TEST_F(StoreTest, OpensAVersion3DatabaseAndMigratesItToVersion4)
{
    fs::create_directories(db());
    GroundTruth truth;
    truth.clip = "07_01.bvh";
    truth.category = "walk";
    truth.madeBy = "a test";
    truth.frames = { 3, 30 };
    std::string document = truthToJsonText(truth);
    for (size_t at = 0; (at = document.find('\'', at)) != std::string::npos; at += 2)
        document.insert(at, "'");
    {
        Raw raw(db() / "library.db", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
        ASSERT_EQ(raw.exec(SqliteStore::libraryDdlV1()), SQLITE_OK);
        ASSERT_EQ(raw.exec(SqliteStore::libraryMigrationV1toV2()), SQLITE_OK);
        ASSERT_EQ(raw.exec(SqliteStore::libraryMigrationV2toV3()), SQLITE_OK);
        ASSERT_EQ(raw.exec("INSERT INTO clips(id, rel_path, format, size, mtime_ns, content_hash, "
                           "note) VALUES(7, '" + kClips[0] + "', 'bvh', 1, 1, '"
                      + std::string(32, '0') + "', 'kept');"
                           "INSERT INTO edits(clip_id, frame, keypose) VALUES(7, 11, 1), (7, 56, 0);"
                           "INSERT INTO library_params(name, value) VALUES('k', '1.75');"
                           "INSERT INTO truth(clip_id, document) VALUES(7, '" + document + "')"),
            SQLITE_OK);
        EXPECT_EQ(raw.one("PRAGMA user_version"), "3");
        EXPECT_EQ(raw.one("PRAGMA application_id"), "0");
    }
    auto lib = Library::open(root.string());
    const auto row = lib->clip(7);
    ASSERT_TRUE(row);
    EXPECT_EQ(row->note, "kept");
    KeyposeEdits expected;
    expected.overrides = { { 11, true }, { 56, false } };
    EXPECT_EQ(lib->edits(7), expected);
    EXPECT_EQ(lib->settings().libraryParams().k, 1.75);
    ASSERT_TRUE(lib->truth(7));
    EXPECT_EQ(lib->truth(7)->frames, (std::vector<int> { 3, 30 }));
    const std::uint64_t stamp = lib->userDataStamp();
    Library::open(root.string())->setOverride(7, 12, true);  // the migrated triggers count
    EXPECT_NE(lib->userDataStamp(), stamp);
    lib.reset();
    Raw raw(db() / "library.db");
    EXPECT_EQ(raw.one("PRAGMA user_version"), std::to_string(SqliteStore::kLibraryVersion));
    EXPECT_EQ(raw.one("PRAGMA application_id"), std::to_string(SqliteStore::kLibraryApplicationId));
    EXPECT_EQ(raw.one("SELECT value FROM meta WHERE key = 'format'"), "keypose-library");
    // Rows from before v4 have no time of change (0); the new one has.
    EXPECT_EQ(raw.one("SELECT changed_at FROM edits WHERE frame = 11"), "0");
    EXPECT_NE(raw.one("SELECT changed_at FROM edits WHERE frame = 12"), "0");
}

TEST_F(StoreTest, OpensAVersion4DatabaseAndMigratesItToVersion5)
{
    fs::create_directories(db());
    {
        Raw raw(db() / "library.db", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
        ASSERT_EQ(raw.exec(SqliteStore::libraryDdlV1()), SQLITE_OK);
        ASSERT_EQ(raw.exec(SqliteStore::libraryMigrationV1toV2()), SQLITE_OK);
        ASSERT_EQ(raw.exec(SqliteStore::libraryMigrationV2toV3()), SQLITE_OK);
        ASSERT_EQ(raw.exec(SqliteStore::libraryMigrationV3toV4()), SQLITE_OK);
        ASSERT_EQ(raw.exec("INSERT INTO clips(id, rel_path, format, size, mtime_ns, content_hash, "
                           "note) VALUES(7, '" + kClips[0] + "', 'bvh', 1, 1, '"
                      + std::string(32, '0') + "', 'kept');"
                           "INSERT INTO edits(clip_id, frame, keypose, changed_at) "
                           "VALUES(7, 11, 1, 5), (7, 56, 0, 6);"
                           "INSERT INTO clip_params(clip_id, name, value) VALUES(7, 'fc', '5')"),
            SQLITE_OK);
        EXPECT_EQ(raw.one("PRAGMA user_version"), "4");
        EXPECT_EQ(raw.one("SELECT count(*) FROM sqlite_master WHERE name = 'tags'"), "0");
    }
    auto lib = Library::open(root.string());
    const auto row = lib->clip(7);
    ASSERT_TRUE(row);
    EXPECT_EQ(row->note, "kept");
    KeyposeEdits expected;
    expected.overrides = { { 11, true }, { 56, false } };
    EXPECT_EQ(lib->edits(7), expected);
    EXPECT_EQ(lib->clipParams(7).fc, 5);
    // A clip from before v5: no stars, no label, no tags.
    EXPECT_EQ(lib->curating().curation(7), Curation {});
    const std::uint64_t stamp = lib->userDataStamp();
    Library::open(root.string())->curating().addTag({ 7 }, "walk");
    EXPECT_NE(lib->userDataStamp(), stamp); // the new table's triggers bump the generation
    lib->curating().setRating({ 7 }, 4);
    lib->curating().setLabel({ 7 }, ColourLabel::Green);
    lib.reset();
    Raw raw(db() / "library.db");
    EXPECT_EQ(raw.one("PRAGMA user_version"), "5");
    EXPECT_EQ(raw.one("SELECT rating || ' ' || label || ' ' || note FROM clips WHERE id = 7"),
        "4 green kept");
    EXPECT_EQ(raw.one("SELECT group_concat(tag) FROM tags WHERE clip_id = 7"), "walk");
    EXPECT_EQ(raw.one("SELECT count(*) FROM sqlite_master WHERE type = 'trigger' "
                      "AND tbl_name = 'tags'"),
        "3");
    EXPECT_EQ(raw.one("SELECT group_concat(frame || ':' || changed_at) FROM "
                      "(SELECT * FROM edits ORDER BY frame)"),
        "11:5,56:6");
    // The schema refuses what the library refuses, whoever writes.
    EXPECT_NE(raw.exec("UPDATE clips SET rating = 6 WHERE id = 7"), SQLITE_OK);
    EXPECT_NE(raw.exec("UPDATE clips SET label = 'orange' WHERE id = 7"), SQLITE_OK);
    EXPECT_NE(raw.exec("INSERT INTO tags(clip_id, tag) VALUES(7, 'WALK')"), SQLITE_OK);
}

TEST_F(StoreTest, RatingsLabelsAndTagsAreOneRowEachAndSeenByAnotherLibraryObject)
{
    auto a = Library::open(root.string());
    a->index();
    const std::int64_t walk = a->files().clipByPath(kClips[0])->id;
    const std::int64_t other = a->files().clipByPath(kClips[1])->id;
    auto b = Library::open(root.string()); // its own connection, as another process
    std::uint64_t stamp = b->userDataStamp();
    const auto changed = [&] {
        const std::uint64_t now = b->userDataStamp();
        const bool moved = now != stamp;
        stamp = now;
        return moved;
    };
    a->curating().setRating({ walk, other }, 3);
    EXPECT_TRUE(changed());
    // another writer, another column of the same row
    b->curating().setLabel({ walk }, ColourLabel::Red);
    EXPECT_FALSE(changed());                 // b's own write: b has nothing to re-read
    EXPECT_NE(a->curating().curation(walk).label, ColourLabel::None);
    a->curating().setRating({ other }, 5);
    a->curating().addTag({ walk }, "  Heel strike\t");
    EXPECT_TRUE(changed());
    b->curating().addTag({ walk, other }, "heel STRIKE"); // the same tag: kept once, first spelling
    b->curating().addTag({ walk }, "Ground truth ✓");
    a->curating().removeTag({ other }, "HEEL strike");
    EXPECT_TRUE(changed());

    // By hand: walk 3 stars, red, {Ground truth ✓, Heel strike}; other 5 stars, no tags.
    const Curation expectWalk { 3, ColourLabel::Red, { "Ground truth ✓", "Heel strike" } };
    const Curation expectOther { 5, ColourLabel::None, {} };
    EXPECT_EQ(b->curating().curation(walk), expectWalk);
    EXPECT_EQ(a->curating().curation(other), expectOther);
    const ClipRow row = *b->clip(walk);
    EXPECT_EQ(row.rating, 3);
    EXPECT_EQ(row.label, ColourLabel::Red);
    EXPECT_EQ(row.tags, expectWalk.tags);
    EXPECT_FALSE(row.hasTruth);
    a->changeTruthMarks(walk, { 10, 50 }, {});
    for (const ClipRow& r : b->clips()) {
        SCOPED_TRACE(r.relPath);
        EXPECT_EQ(r.hasTruth, r.id == walk);
        EXPECT_EQ(r.tags, r.id == walk ? expectWalk.tags : std::vector<std::string> {});
        EXPECT_EQ(r.rating, r.id == walk ? 3 : 5);
    }
    EXPECT_EQ(a->curating().allTags(), expectWalk.tags);

    // An independent view of the rows.
    Raw raw(db() / "library.db");
    EXPECT_EQ(raw.one("SELECT count(*) FROM tags"), "2");
    EXPECT_EQ(raw.one("SELECT group_concat(rating || label, ' ') FROM "
                      "(SELECT * FROM clips ORDER BY id)"),
        walk < other ? "3red 5none" : "5none 3red");

    stamp = b->userDataStamp();
    // Refused, with nothing stored: a bad rating, a bad tag, an unknown clip among good ones.
    EXPECT_THROW(a->curating().setRating({ walk }, 6), LibraryError);
    EXPECT_THROW(a->curating().setRating({ walk }, -1), LibraryError);
    EXPECT_THROW(a->curating().addTag({ walk }, "a,b"), LibraryError);
    EXPECT_THROW(a->curating().addTag({ walk }, "two\nlines"), LibraryError);
    EXPECT_THROW(a->curating().addTag({ walk }, " \t "), LibraryError);
    EXPECT_THROW(a->curating().setRating({ walk, 999 }, 1), LibraryError);
    EXPECT_THROW(a->curating().addTag({ walk, 999 }, "x"), LibraryError);
    EXPECT_THROW(a->curating().curation(999), LibraryError);
    EXPECT_EQ(b->curating().curation(walk), expectWalk);
    EXPECT_FALSE(changed());
}

TEST_F(StoreTest, CurationFollowsAMovedClipAndGoesWithAForgottenOne)
{
    auto lib = Library::open(root.string());
    lib->index();
    const std::int64_t id = lib->files().clipByPath(kClips[0])->id;
    lib->curating().setRating({ id }, 2);
    lib->curating().setLabel({ id }, ColourLabel::Purple);
    lib->curating().addTag({ id }, "moved");
    // Renamed into another folder: the same clip (content hash), its curating with it.
    fs::create_directories(root / "elsewhere");
    fs::rename(root / kClips[0], root / "elsewhere" / "walk.bvh");
    EXPECT_EQ(lib->index().moved, 1);
    const auto row = lib->files().clipByPath("elsewhere/walk.bvh");
    ASSERT_TRUE(row);
    EXPECT_EQ(row->id, id);
    EXPECT_EQ(lib->curating().curation(id), (Curation { 2, ColourLabel::Purple, { "moved" } }));
    // Gone for good: `forget` drops its tag rows too (foreign key, on delete cascade).
    fs::remove(root / "elsewhere" / "walk.bvh");
    lib->index();
    ASSERT_TRUE(lib->files().forget(id));
    lib.reset();
    Raw raw(db() / "library.db");
    EXPECT_EQ(raw.one("SELECT count(*) FROM tags"), "0");
}

TEST(Curation, LabelNamesAndTagsReadAsWritten)
{
    for (const std::string& name : labelNames())
        EXPECT_EQ(labelName(*parseLabel(name)), name);
    EXPECT_EQ(parseLabel("Purple"), ColourLabel::Purple);
    EXPECT_EQ(parseLabel("orange"), std::nullopt);
    EXPECT_EQ(parseLabel(""), std::nullopt);
    EXPECT_EQ(normaliseTag("  Run\t"), "Run");
    EXPECT_EQ(normaliseTag("a b"), "a b");
    EXPECT_TRUE(sameTag("Heel Strike", "heel strike"));
    EXPECT_FALSE(sameTag("heel", "heels"));
    try {
        normaliseTag("walk,run");
        ADD_FAILURE() << "a comma was accepted";
    } catch (const LibraryError& e) {
        EXPECT_NE(std::string(e.what()).find("tag 'walk,run': error: a tag cannot hold a comma"),
            std::string::npos)
            << e.what();
    }
}

// Holds library.db's write lock exclusively (locking_mode=EXCLUSIVE: even readers wait) from a
// second connection, for `hold`, then commits a note and lets go.
std::thread holdLock(const fs::path& file, std::chrono::milliseconds hold, std::atomic<bool>& held)
{
    return std::thread([file, hold, &held] {
        Raw raw(file);
        EXPECT_EQ(raw.exec("PRAGMA locking_mode=EXCLUSIVE; BEGIN EXCLUSIVE; "
                           "UPDATE clips SET note = 'held' WHERE id = 1"),
            SQLITE_OK);
        held = true;
        std::this_thread::sleep_for(hold);
        EXPECT_EQ(raw.exec("COMMIT"), SQLITE_OK);
    });
}

// Each test that changes KEYPOSE_BUSY_TIMEOUT_MS puts it back.
struct BusyTimeout {
    explicit BusyTimeout(const char* ms) { ::setenv("KEYPOSE_BUSY_TIMEOUT_MS", ms, 1); }
    ~BusyTimeout() { ::unsetenv("KEYPOSE_BUSY_TIMEOUT_MS"); }
};

TEST_F(StoreTest, ALockedLibraryIsWaitedForNotSetAside)
{
    KeyposeEdits edits;
    std::int64_t id = 0;
    {
        auto lib = Library::open(root.string());
        lib->index();
        id = lib->files().clipByPath(kClips[0])->id;
        lib->changeOverrides(id, { { 3, true }, { 8, false } });
        edits = lib->edits(id);
    }
    std::atomic<bool> held { false };
    std::thread holder = holdLock(db() / "library.db", std::chrono::milliseconds(1500), held);
    while (!held)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    // Opened while the other connection holds the lock: it waits, then opens (main: the
    // quick_check ran before the busy timeout was set and the library was renamed aside).
    std::unique_ptr<Library> lib;
    EXPECT_NO_THROW(lib = Library::open(root.string()));
    holder.join();
    EXPECT_EQ(filesWith("damaged"), std::vector<std::string> {});
    ASSERT_TRUE(lib);
    EXPECT_EQ(lib->edits(id), edits);
    EXPECT_EQ(lib->clip(1)->note, "held"); // the other connection's write is there too
}

TEST_F(StoreTest, ALibraryBusyLongerThanTheTimeoutIsABusyErrorNotDamage)
{
    std::int64_t id = 0;
    {
        auto lib = Library::open(root.string());
        lib->index();
        id = lib->files().clipByPath(kClips[0])->id;
        lib->setOverride(id, 5, true);
    }
    const BusyTimeout timeout("200");
    std::atomic<bool> held { false };
    std::thread holder = holdLock(db() / "library.db", std::chrono::milliseconds(2500), held);
    while (!held)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::string message;
    try {
        Library::open(root.string());
    } catch (const LibraryError& e) {
        message = e.what();
    }
    holder.join();
    EXPECT_NE(message.find("library.db: error: the library is busy (another Keypose is writing)"),
        std::string::npos)
        << message;
    EXPECT_EQ(message.find("damaged"), std::string::npos) << message;
    EXPECT_EQ(filesWith("damaged"), std::vector<std::string> {});
    auto lib = Library::open(root.string()); // free again: opens, nothing lost
    EXPECT_EQ(lib->edits(id).overrides, (std::map<int, bool> { { 5, true } }));
}

TEST_F(StoreTest, CorruptionTwiceInOneSecondIsSetAsideUnderTwoNames)
{
    std::vector<std::string> garbage;
    for (int round = 0; round < 2; ++round) {
        Library::open(root.string())->settings().setLibraryParam("k", round ? "2" : "1");
        std::string bytes(40000, '\0');
        for (size_t i = 0; i < bytes.size(); ++i)
            bytes[i] = static_cast<char>(((i + round * 7919) * 2654435761u) >> 13);
        garbage.push_back(bytes);
        writeFile(db() / "library.db", bytes);
        fs::remove(db() / "library.db-wal");
        fs::remove(db() / "library.db-shm");
        std::string message;
        try {
            Library::open(root.string());
        } catch (const LibraryError& e) {
            message = e.what();
        }
        EXPECT_NE(message.find("damaged"), std::string::npos) << message;
        const auto aside = filesWith("library.db.damaged-");
        ASSERT_EQ(aside.size(), static_cast<size_t>(round + 1));
        // The message says where it went.
        EXPECT_NE(message.find(aside.back()), std::string::npos) << message;
    }
    // Both kept, each with its own bytes: the second never replaced the first.
    std::multiset<std::string> kept;
    for (const std::string& name : filesWith("library.db.damaged-"))
        kept.insert(readFile(db() / name));
    EXPECT_EQ(kept, (std::multiset<std::string>(garbage.begin(), garbage.end())));
}

TEST_F(StoreTest, AForeignSqliteFileIsRefusedAndLeftUnchanged)
{
    fs::create_directories(db());
    const std::vector<std::string> setups = {
        // Another program's database.
        "CREATE TABLE photos(id INTEGER PRIMARY KEY, path TEXT); "
        "INSERT INTO photos(path) VALUES('a.jpg'), ('b.jpg');",
        // Another program's, with tables named like ours but its own application id.
        "PRAGMA application_id = 42; CREATE TABLE meta(key TEXT, value TEXT); "
        "CREATE TABLE clips(id INTEGER PRIMARY KEY); INSERT INTO meta VALUES('x', 'y');",
    };
    for (const std::string& setup : setups) {
        SCOPED_TRACE(setup);
        fs::remove_all(db());
        fs::create_directories(db());
        {
            Raw raw(db() / "library.db", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
            ASSERT_EQ(raw.exec(setup), SQLITE_OK);
        }
        const std::string before = readFile(db() / "library.db");
        std::string message;
        try {
            Library::open(root.string());
        } catch (const LibraryError& e) {
            message = e.what();
        }
        EXPECT_NE(message.find("is not a Keypose library (application id"), std::string::npos)
            << message;
        EXPECT_EQ(readFile(db() / "library.db"), before); // byte for byte
        EXPECT_FALSE(fs::exists(db() / "library.db-wal"));
        EXPECT_FALSE(fs::exists(db() / "library.db-shm"));
        EXPECT_EQ(filesWith("damaged"), std::vector<std::string> {});
    }
}

TEST_F(StoreTest, ANewLibraryHasOurApplicationIdAndNoTemporaryFileLeft)
{
    Library::open(root.string());
    Raw raw(db() / "library.db");
    EXPECT_EQ(raw.one("PRAGMA application_id"), std::to_string(SqliteStore::kLibraryApplicationId));
    EXPECT_EQ(raw.one("PRAGMA user_version"), std::to_string(SqliteStore::kLibraryVersion));
    EXPECT_EQ(raw.one("SELECT value FROM meta WHERE key = 'format'"), "keypose-library");
    EXPECT_EQ(filesWith(".new-"), std::vector<std::string> {});
}

// cache.db damaged in each way the issue measured: the next commands rebuild it silently, the
// index succeeds and the new cache passes integrity_check; library.db's edits are untouched.
TEST_F(StoreTest, ADamagedCacheIsRebuiltAndTheEditsKept)
{
    std::int64_t id = 0;
    KeyposeEdits edits;
    {
        auto lib = Library::open(root.string());
        lib->index();
        id = lib->files().clipByPath(kClips[0])->id;
        lib->changeOverrides(id, { { 2, true }, { 9, true } });
        edits = lib->edits(id);
    }
    const std::string library = readFile(db() / "library.db");
    const auto pristine = readFile(db() / "cache.db");
    ASSERT_FALSE(fs::exists(db() / "cache.db-wal")); // checkpointed at close
    const size_t page = 4096;
    ASSERT_GE(pristine.size(), 8 * page);
    auto garbage = [](size_t n, unsigned seed) {
        std::string g(n, '\0');
        for (size_t i = 0; i < n; ++i)
            g[i] = static_cast<char>(((i + seed) * 2654435761u) >> 11);
        return g;
    };
    const std::vector<std::pair<std::string, std::function<void()>>> damages = {
        { "4 garbage pages, header intact",
            [&] {
                std::string b = pristine;
                b.replace(page, 4 * page, garbage(4 * page, 1));
                writeFile(db() / "cache.db", b);
            } },
        { "1 garbage page (the last)",
            [&] {
                std::string b = pristine;
                b.replace(b.size() - page, page, garbage(page, 2));
                writeFile(db() / "cache.db", b);
            } },
        { "a directory named cache.db",
            [&] {
                fs::remove(db() / "cache.db");
                fs::create_directories(db() / "cache.db");
                writeFile(db() / "cache.db" / "inside", "x");
            } },
    };
    for (const auto& [what, damage] : damages) {
        SCOPED_TRACE(what);
        for (const auto& f : fs::directory_iterator(db()))
            if (f.path().filename().string().rfind("cache.db", 0) == 0)
                fs::remove_all(f.path());
        writeFile(db() / "cache.db", pristine);
        damage();
        std::unique_ptr<Library> lib;
        ASSERT_NO_THROW(lib = Library::open(root.string()));
        EXPECT_NO_THROW(lib->clips());
        IndexSummary s;
        ASSERT_NO_THROW(s = lib->index());
        EXPECT_EQ(s.failed, 0);
        EXPECT_TRUE(lib->clip(id)->analysed);
        EXPECT_EQ(lib->edits(id), edits);
        EXPECT_NO_THROW(lib->poses().similar(id, lib->clip(id)->keyposes.front(), 5));
        lib.reset();
        Raw raw(db() / "cache.db");
        EXPECT_EQ(raw.one("PRAGMA integrity_check"), "ok");
        EXPECT_EQ(raw.one("SELECT count(*) FROM results"), std::to_string(kClips.size()));
        // What a user made, in library.db, survived: the same edits in an intact file.
        Raw libraryDb(db() / "library.db");
        EXPECT_EQ(libraryDb.one("PRAGMA integrity_check"), "ok");
        EXPECT_EQ(libraryDb.one("SELECT count(*) FROM edits"), "2");
    }
    (void)library;
}

// The cache damaged while a Library is open (no check at open can see it): the next thumbnail,
// search and list rebuild it and go on instead of failing with "malformed" (main: LibraryError
// from every one of them until cache.db is deleted by hand).
TEST_F(StoreTest, ACacheDamagedWhileOpenIsRebuiltByTheNextRead)
{
    std::int64_t id = 0;
    {
        auto lib = Library::open(root.string());
        lib->index();
        id = lib->files().clipByPath(kClips[0])->id;
        lib->setOverride(id, 4, true);
        for (int f = 0; f < 40; ++f)
            lib->thumbnails().storeThumbnail(
                id, f, 96, std::vector<unsigned char>(3000, static_cast<unsigned char>(f)));
    }
    auto lib = Library::open(root.string());
    const std::string bytes = readFile(db() / "cache.db");
    ASSERT_GE(bytes.size(), 16u * 4096);
    {
        std::string g(bytes.size() - 4096, '\0');
        for (size_t i = 0; i < g.size(); ++i)
            g[i] = static_cast<char>((i * 2654435761u) >> 9);
        std::fstream f(db() / "cache.db", std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(4096);
        f.write(g.data(), static_cast<std::streamsize>(g.size()));
    }
    std::optional<std::vector<unsigned char>> png;
    EXPECT_NO_THROW(png = lib->thumbnails().thumbnail(id, 3, 96));
    EXPECT_FALSE(png); // a new, empty cache
    EXPECT_NO_THROW(lib->clips());
    EXPECT_EQ(lib->edits(id).overrides, (std::map<int, bool> { { 4, true } }));
    const IndexSummary s = lib->index();
    EXPECT_EQ(s.analysed, static_cast<int>(kClips.size()));
    EXPECT_EQ(s.failed, 0);
    EXPECT_FALSE(lib->poses().similar(id, 4, 3).empty());
    lib.reset();
    Raw raw(db() / "cache.db");
    EXPECT_EQ(raw.one("PRAGMA integrity_check"), "ok");
}

} // namespace
} // namespace keypose::library
