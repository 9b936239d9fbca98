// Ground truth in a library (schema 3, issue 8): a version-2 library.db migrates and keeps what
// it held; Library::truth / setTruth store the truth document of a clip, read back by a second
// path (the raw row parsed by the file format's reader), surviving a reopen; an unreadable
// truth is refused and leaves the stored one.
#include "core/evaluation/truth.h"
#include "core/library/library.h"
#include "core/library/sqlite_store.h"
#include "core/model/error.h"
#include "test_support.h"

#include <sqlite3.h>

namespace keypose::library {
namespace {

namespace fs = std::filesystem;

struct TruthLibraryTest : ::testing::Test {
    fs::path tmp, root;
    void SetUp() override
    {
        if (!fs::exists(test::mocapDir() / "bvh/07_01.bvh")) {
            if (test::inCi())
                FAIL() << "missing real clips in " << test::mocapDir() << " (CI=true)";
            GTEST_SKIP() << "missing real clips in " << test::mocapDir();
        }
        std::string tmpl = (fs::temp_directory_path() / "keypose-truth-XXXXXX").string();
        tmp = ::mkdtemp(tmpl.data());
        root = tmp / "lib";
        fs::create_directories(root / "bvh");
        fs::copy_file(test::mocapDir() / "bvh/07_01.bvh", root / "bvh/07_01.bvh");
    }
    void TearDown() override
    {
        std::error_code ec;
        if (!tmp.empty())
            fs::remove_all(tmp, ec);
    }
    fs::path libraryDb() const { return root / ".keypose" / "library.db"; }
    // Runs `sql` on library.db with a connection of the test's own.
    void exec(const std::string& sql)
    {
        sqlite3* raw = nullptr;
        ASSERT_EQ(sqlite3_open(libraryDb().c_str(), &raw), SQLITE_OK);
        char* error = nullptr;
        const int rc = sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, &error);
        const std::string message = error ? error : "";
        sqlite3_free(error);
        sqlite3_close(raw);
        ASSERT_EQ(rc, SQLITE_OK) << message;
    }
    // One text value, or "<none>".
    std::string scalar(const std::string& sql)
    {
        sqlite3* raw = nullptr;
        EXPECT_EQ(sqlite3_open(libraryDb().c_str(), &raw), SQLITE_OK);
        sqlite3_stmt* st = nullptr;
        sqlite3_prepare_v2(raw, sql.c_str(), -1, &st, nullptr);
        std::string out = "<none>";
        if (sqlite3_step(st) == SQLITE_ROW)
            out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
        sqlite3_finalize(st);
        sqlite3_close(raw);
        return out;
    }
    GroundTruth shippedTruth() const
    {
        return loadTruth((test::testDataDir() / "truth/07_01.bvh.truth.json").string());
    }
};

void expectSameTruth(const GroundTruth& a, const GroundTruth& b)
{
    EXPECT_EQ(a.clip, b.clip);
    EXPECT_EQ(a.category, b.category);
    EXPECT_EQ(a.frames, b.frames);
    ASSERT_EQ(a.span.has_value(), b.span.has_value());
    if (a.span) {
        EXPECT_EQ(a.span->first, b.span->first);
        EXPECT_EQ(a.span->last, b.span->last);
    }
    EXPECT_EQ(a.tolerance, b.tolerance);
    EXPECT_EQ(a.madeBy, b.madeBy);
    EXPECT_EQ(a.method, b.method);
}

TEST_F(TruthLibraryTest, Version2DatabaseMigratesKeepingEditsAndNotesAndStoresTruth)
{
    fs::create_directories(libraryDb().parent_path());
    exec(SqliteStore::libraryDdlV1()); // a version-2 file, as the release before schema 3 left it
    exec(SqliteStore::libraryMigrationV1toV2());
    exec("INSERT INTO clips(id, rel_path, format, size, mtime_ns, content_hash, note) VALUES(7, "
         "'bvh/07_01.bvh', 'bvh', 1, 1, '" + std::string(32, '0') + "', 'left heel');"
         "INSERT INTO edits(clip_id, frame, keypose) VALUES(7, 80, 1);");

    const GroundTruth truth = shippedTruth();
    {
        auto lib = Library::open(root.string());
        EXPECT_EQ(lib->clip(7)->note, "left heel");
        EXPECT_EQ(lib->edits(7).overrides, (std::map<int, bool> { { 80, true } }));
        EXPECT_FALSE(lib->truth(7)); // none yet
        lib->setTruth(7, truth);
    }
    // Migrated through v3 (truth) to the current schema (v4 since issue 14).
    EXPECT_EQ(scalar("PRAGMA user_version"), std::to_string(SqliteStore::kLibraryVersion));
    EXPECT_GE(SqliteStore::kLibraryVersion, 3);
    // The row holds the file format's document: the format's own reader reads it.
    const std::string document = scalar("SELECT document FROM truth WHERE clip_id = 7");
    expectSameTruth(truthFromJsonText(document, "row"), truth);

    auto reopened = Library::open(root.string());
    const std::optional<GroundTruth> back = reopened->truth(7);
    ASSERT_TRUE(back);
    expectSameTruth(*back, truth);
}

TEST_F(TruthLibraryTest, SetTruthReplacesDeletesAndRefusesWhatCannotBeReadBack)
{
    auto lib = Library::open(root.string());
    lib->index();
    const std::optional<ClipRow> row = lib->files().clipByPath("bvh/07_01.bvh");
    ASSERT_TRUE(row);
    GroundTruth truth = shippedTruth();
    lib->setTruth(row->id, truth);

    GroundTruth moved = truth;
    moved.frames.back() += 3;
    moved.madeBy = "a tester";
    lib->setTruth(row->id, moved);
    expectSameTruth(*lib->truth(row->id), moved);
    EXPECT_EQ(scalar("SELECT count(*) FROM truth"), "1");

    // One frame and no tolerance: the format cannot score it, so it is not stored.
    GroundTruth single = truth;
    single.frames = { 60 };
    single.span.reset();
    EXPECT_THROW(lib->setTruth(row->id, single), ParseError);
    expectSameTruth(*lib->truth(row->id), moved);

    lib->setTruth(row->id, std::nullopt);
    EXPECT_FALSE(lib->truth(row->id));
    EXPECT_EQ(scalar("SELECT count(*) FROM truth"), "0");
    EXPECT_THROW(lib->setTruth(9999, truth), LibraryError);
}

} // namespace
} // namespace keypose::library
