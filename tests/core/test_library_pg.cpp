// The team library on PostgreSQL (issue 20): the library's user data through the same
// Library API on both backends (value-parameterised: SQLite and a real PostgreSQL 15 server
// started by tests/scripts/pg_test_server.sh, CTest fixture "pg"), and what only the server
// has: who and when of each edit row, two processes writing one clip, a schema newer than the
// app, an unreachable server, the server stopped mid-way. Each test gets its own database;
// the clips are temporary copies of the shared ones.
#include "core/library/library.h"
#include "core/library/pg_store.h"
#include "test_support.h"

#include <libpq-fe.h>

#include <atomic>
#include <cstdlib>
#include <sys/wait.h>
#include <unistd.h>

namespace keypose::library {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

const std::vector<std::string> kClips = { "bvh/07_01.bvh", "bvh/05_20.bvh" };

std::string adminUrl()
{
    const char* env = std::getenv("KEYPOSE_PG_URL");
    return env ? env : "";
}

// A raw libpq connection: the tests' own, independent view of the server.
struct Raw {
    PGconn* c = nullptr;
    explicit Raw(const std::string& url)
        : c(PQconnectdb(url.c_str()))
    {
        if (PQstatus(c) != CONNECTION_OK)
            ADD_FAILURE() << "cannot connect: " << PQerrorMessage(c);
    }
    ~Raw() { PQfinish(c); }
    std::vector<std::vector<std::string>> rows(const std::string& sql)
    {
        PGresult* r = PQexec(c, sql.c_str());
        std::vector<std::vector<std::string>> out;
        const auto st = PQresultStatus(r);
        if (st != PGRES_TUPLES_OK && st != PGRES_COMMAND_OK)
            ADD_FAILURE() << sql << ": " << PQresultErrorMessage(r);
        for (int i = 0; st == PGRES_TUPLES_OK && i < PQntuples(r); ++i) {
            out.emplace_back();
            for (int j = 0; j < PQnfields(r); ++j)
                out.back().push_back(PQgetvalue(r, i, j));
        }
        PQclear(r);
        return out;
    }
    std::string one(const std::string& sql)
    {
        const auto r = rows(sql);
        return r.empty() || r[0].empty() ? "" : r[0][0];
    }
};

// A database of its own on the test server, dropped at the end.
struct TestDatabase {
    std::string name;
    std::string url;
    TestDatabase()
    {
        static std::atomic<int> counter { 0 };
        name = "kp_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
        Raw admin(adminUrl());
        admin.rows("CREATE DATABASE " + name);
        // The admin URI (postgresql://keypose@/postgres?host=DIR) with this database's name.
        url = adminUrl();
        const auto at = url.find("/postgres");
        if (at == std::string::npos)
            ADD_FAILURE() << "KEYPOSE_PG_URL is not of the form postgresql://USER@/postgres?host=DIR";
        else
            url.replace(at, 9, "/" + name);
    }
    ~TestDatabase()
    {
        Raw admin(adminUrl());
        admin.rows("DROP DATABASE IF EXISTS " + name + " WITH (FORCE)");
    }
};

bool haveClips(std::string& why)
{
    if (!fs::exists(test::mocapDir() / kClips[0])) {
        why = "missing real clips in " + test::mocapDir().string();
        return false;
    }
    return true;
}

bool haveServer(std::string& why)
{
    if (adminUrl().empty()) {
        why = "no PostgreSQL test server (KEYPOSE_PG_URL unset; CTest fixture \"pg\")";
        return false;
    }
    return true;
}

void copyClips(const fs::path& root)
{
    for (const std::string& r : kClips) {
        fs::create_directories((root / r).parent_path());
        fs::copy_file(test::mocapDir() / r, root / r);
    }
}

enum class Backend { Sqlite, Postgres };
void PrintTo(Backend b, std::ostream* os)
{
    *os << (b == Backend::Sqlite ? "sqlite" : "postgres");
}

class LibraryBackendTest : public ::testing::TestWithParam<Backend> {
protected:
    TempDir tmp;
    fs::path root;
    std::unique_ptr<TestDatabase> database;

    void SetUp() override
    {
        std::string why;
        if (!haveClips(why) || (GetParam() == Backend::Postgres && !haveServer(why))) {
            if (test::inCi())
                FAIL() << why << " (CI=true)";
            GTEST_SKIP() << why;
        }
        root = tmp.path / "lib";
        copyClips(root);
        if (GetParam() == Backend::Postgres) {
            database = std::make_unique<TestDatabase>();
            PgStore::initServer(database->url);
        }
    }
    std::string server() const { return database ? database->url : ""; }
    // Another machine's view: the same clips under another root, its own local cache.
    std::unique_ptr<Library> open(const fs::path& at = {}) const
    {
        return Library::open((at.empty() ? root : at).string(), {}, server());
    }
};

TEST_P(LibraryBackendTest, UserDataRoundTripsThroughASecondConnection)
{
    auto lib = open();
    const IndexSummary s = lib->index();
    ASSERT_EQ(lib->clips().size(), kClips.size());
    const std::int64_t id = lib->files().clipByPath(kClips[0])->id;
    const std::int64_t other = lib->files().clipByPath(kClips[1])->id;
    // The analyses are in the (local) cache: every clip analysed.
    for (const ClipRow& row : lib->clips())
        EXPECT_TRUE(row.analysed) << row.relPath << ": " << row.problem;
    EXPECT_TRUE(lib->analysis(id).has_value());
    lib->setOverride(id, 12, true);
    lib->setOverride(id, 5, false);
    lib->changeOverrides(id, { { 20, false }, { 12, std::nullopt }, { 30, true } });
    lib->setNote(id, "stride ok; ünïcode 'quoted'");
    GroundTruth truth;
    truth.clip = fs::path(kClips[0]).filename().string();
    truth.category = "walk";
    truth.frames = { 10, 50, 90 };
    truth.madeBy = "test";
    lib->setTruth(id, truth);
    lib->changeTruthMarks(id, { 70 }, { 50 });
    lib->settings().setLibraryParam("k", "3.1");
    lib->settings().setClipParam(other, "fps", std::optional<std::string>("60"));
    lib->curating().setRating({ id, other }, 4);
    lib->curating().setLabel({ other }, ColourLabel::Green);
    lib->curating().addTag({ id }, "Walk");
    lib->curating().addTag({ id }, "walk"); // the same tag in another case: kept once
    lib->curating().addTag({ id, other }, "cmu");
    lib.reset();

    // By hand: +12 -5, then -20, 12 back to automatic, +30.
    KeyposeEdits expected;
    expected.overrides = { { 5, false }, { 20, false }, { 30, true } };
    auto again = open();
    EXPECT_EQ(again->edits(id), expected);
    EXPECT_EQ(again->clip(id)->note, "stride ok; ünïcode 'quoted'");
    const auto t = again->truth(id);
    ASSERT_TRUE(t.has_value());
    EXPECT_EQ(t->frames, (std::vector<int> { 10, 70, 90 }));
    EXPECT_EQ(t->category, "walk");
    EXPECT_DOUBLE_EQ(again->clipParams(other).fps, 60.0);
    EXPECT_DOUBLE_EQ(again->settings().libraryParams().k, 3.1);
    const Curation c = again->curating().curation(id);
    EXPECT_EQ(c.rating, 4);
    EXPECT_EQ(c.tags, (std::vector<std::string> { "cmu", "Walk" }));
    EXPECT_EQ(again->curating().curation(other).label, ColourLabel::Green);
    EXPECT_EQ(again->curating().allTags(), (std::vector<std::string> { "cmu", "Walk" }));
    (void)s;
    again->curating().removeTag({ id }, "WALK");
    again->resetEdits(id);
    EXPECT_TRUE(open()->edits(id).empty());
    EXPECT_EQ(open()->curating().curation(id).tags, (std::vector<std::string> { "cmu" }));
}

TEST_P(LibraryBackendTest, UserDataStampSeesAnotherWriterNotItsOwn)
{
    auto lib = open();
    lib->index();
    const std::int64_t id = lib->clips().front().id;
    auto other = open();
    const std::uint64_t before = lib->userDataStamp();
    lib->setOverride(id, 3, true); // its own write: its stamp as it was
    EXPECT_EQ(lib->userDataStamp(), before);
    const std::uint64_t seen = other->userDataStamp();
    lib->setNote(id, "x");
    EXPECT_NE(other->userDataStamp(), seen); // another writer's commit
    const std::uint64_t mid = lib->userDataStamp();
    other->setOverride(id, 4, false);
    EXPECT_NE(lib->userDataStamp(), mid);
}

TEST_P(LibraryBackendTest, AMovedClipKeepsItsIdEditsAndTruthAForgottenOneTakesThemAlong)
{
    auto lib = open();
    lib->index();
    const ClipRow before = *lib->files().clipByPath(kClips[0]);
    KeyposeEdits e;
    e.overrides = { { 3, true }, { before.automatic.front(), false } };
    lib->files().setEdits(before.id, e); // replaceEdits: a sidecar's set
    GroundTruth truth;
    truth.clip = "renamed.bvh";
    truth.frames = { 4, 40 };
    truth.madeBy = "test";
    lib->setTruth(before.id, truth);
    lib->curating().addTag({ before.id }, "moved");
    fs::create_directories(root / "walks" / "deeper");
    fs::rename(root / kClips[0], root / "walks/deeper/renamed.bvh");
    const IndexSummary s = lib->index();
    EXPECT_EQ(s.moved, 1);
    EXPECT_EQ(s.added, 0);
    EXPECT_EQ(s.analysed, 0); // the local cache's result still holds
    const auto after = open()->files().clipByPath("walks/deeper/renamed.bvh");
    ASSERT_TRUE(after);
    EXPECT_EQ(after->id, before.id);
    EXPECT_EQ(lib->edits(after->id), e);
    EXPECT_EQ(after->keyposes, applyEdits(before.automatic, e));
    EXPECT_EQ(lib->truth(after->id)->frames, truth.frames);

    fs::remove(root / "walks/deeper/renamed.bvh");
    EXPECT_EQ(lib->index().missing, 1);
    EXPECT_TRUE(lib->clip(before.id)->missing);
    EXPECT_EQ(lib->edits(before.id), e); // kept while missing
    EXPECT_TRUE(lib->files().forget(before.id));
    auto fresh = open();
    EXPECT_FALSE(fresh->clip(before.id));
    EXPECT_TRUE(fresh->edits(before.id).empty());
    EXPECT_FALSE(fresh->truth(before.id));
    EXPECT_TRUE(fresh->curating().allTags().empty());
    EXPECT_EQ(fresh->clips().size(), kClips.size() - 1);
}

TEST_P(LibraryBackendTest, OutOfRangeCuratingIsRefusedAndNothingStored)
{
    auto lib = open();
    lib->index();
    const std::int64_t id = lib->clips().front().id;
    lib->curating().setRating({ id }, 2);
    EXPECT_THROW(lib->curating().setRating({ id }, 6), LibraryError);
    EXPECT_THROW(lib->curating().setRating({ id, 987654 }, 3), LibraryError); // unknown id
    EXPECT_EQ(open()->curating().curation(id).rating, 2);
    EXPECT_THROW(lib->curating().addTag({ id }, "a,b"), LibraryError);
    EXPECT_TRUE(open()->curating().curation(id).tags.empty());
}

INSTANTIATE_TEST_SUITE_P(Backends, LibraryBackendTest,
    ::testing::Values(Backend::Sqlite, Backend::Postgres),
    [](const auto& info) { return info.param == Backend::Sqlite ? "sqlite" : "postgres"; });

// ---- only the server ----

class PgLibraryTest : public ::testing::Test {
protected:
    TempDir tmp;
    fs::path root;
    std::unique_ptr<TestDatabase> database;
    void SetUp() override
    {
        std::string why;
        if (!haveClips(why) || !haveServer(why)) {
            if (test::inCi())
                FAIL() << why << " (CI=true)";
            GTEST_SKIP() << why;
        }
        root = tmp.path / "lib";
        copyClips(root);
        database = std::make_unique<TestDatabase>();
    }
};

TEST_F(PgLibraryTest, EditRowsCarryWhoAndWhenOneRowPerOverride)
{
    PgStore::initServer(database->url);
    auto lib = Library::open(root.string(), {}, database->url);
    lib->index();
    const std::int64_t id = lib->files().clipByPath(kClips[0])->id;
    const auto ms = [] {
        return std::chrono::duration_cast<std::chrono::milliseconds>(
            std::chrono::system_clock::now().time_since_epoch())
            .count();
    };
    const std::int64_t before = ms();
    lib->changeOverrides(id, { { 7, true }, { 8, false } });
    const std::int64_t after = ms();
    Raw raw(database->url);
    const auto rows = raw.rows("SELECT frame, keypose, changed_by, changed_at FROM keypose.edits "
                               "WHERE clip_id = " + std::to_string(id) + " ORDER BY frame");
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0][0], "7");
    EXPECT_EQ(rows[0][1], "t");
    EXPECT_EQ(rows[1][1], "f");
    EXPECT_EQ(rows[0][2], raw.one("SELECT current_user")); // the writer's role
    EXPECT_GE(std::stoll(rows[0][3]), before);
    EXPECT_LE(std::stoll(rows[0][3]), after);
    // The clip's key is its path under the root: another machine with the share elsewhere
    // sees the same clip with the same id and its edits.
    const fs::path elsewhere = tmp.path / "mounted" / "here";
    copyClips(elsewhere);
    auto remote = Library::open(elsewhere.string(), (tmp.path / "remote-db").string(),
        database->url);
    remote->index();
    EXPECT_EQ(remote->clips().size(), kClips.size());
    EXPECT_EQ(remote->files().clipByPath(kClips[0])->id, id);
    EXPECT_EQ(remote->edits(id).overrides.size(), 2u);
    EXPECT_EQ(raw.one("SELECT count(*) FROM keypose.clips"), std::to_string(kClips.size()));
}

TEST_F(PgLibraryTest, TwoProcessesWritingOneClipLoseNoEdit)
{
    PgStore::initServer(database->url);
    std::int64_t id = 0;
    {
        auto lib = Library::open(root.string(), {}, database->url);
        lib->index();
        id = lib->files().clipByPath(kClips[0])->id;
    }
    constexpr int kEach = 60;
    std::vector<pid_t> children;
    for (int w = 0; w < 2; ++w) {
        const pid_t pid = ::fork();
        if (pid == 0) {
            int rc = 0;
            try {
                auto lib = Library::open(root.string(), {}, database->url);
                for (int i = 0; i < kEach; ++i) {
                    lib->setOverride(id, 1000 * (w + 1) + i, i % 2 == 0); // its own frames
                    lib->setOverride(id, 1, w == 0); // one frame both write
                }
            } catch (const std::exception& e) {
                std::fprintf(stderr, "writer %d: %s\n", w, e.what());
                rc = 1;
            }
            ::_exit(rc);
        }
        children.push_back(pid);
    }
    for (pid_t pid : children) {
        int status = 0;
        ::waitpid(pid, &status, 0);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    auto lib = Library::open(root.string(), {}, database->url);
    const KeyposeEdits e = lib->edits(id);
    EXPECT_EQ(e.overrides.size(), 2u * kEach + 1);
    for (int w = 0; w < 2; ++w)
        for (int i = 0; i < kEach; ++i) {
            const auto it = e.overrides.find(1000 * (w + 1) + i);
            ASSERT_NE(it, e.overrides.end()) << "lost frame " << 1000 * (w + 1) + i;
            EXPECT_EQ(it->second, i % 2 == 0);
        }
    EXPECT_TRUE(e.overrides.count(1)); // last writer wins; either value
}

TEST_F(PgLibraryTest, ASchemaNewerThanTheAppIsRefused)
{
    PgStore::initServer(database->url);
    Raw raw(database->url);
    raw.rows("UPDATE keypose.schema_version SET version = " + std::to_string(PgStore::kServerVersion + 1));
    try {
        Library::open(root.string(), {}, database->url);
        FAIL() << "a newer schema was opened";
    } catch (const LibraryError& e) {
        EXPECT_NE(std::string(e.what()).find("newer than this Keypose"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("server postgresql://"), std::string::npos) << e.what();
    }
    EXPECT_THROW(PgStore::initServer(database->url), LibraryError);
    EXPECT_EQ(raw.one("SELECT version FROM keypose.schema_version"),
        std::to_string(PgStore::kServerVersion + 1)); // untouched
}

TEST_F(PgLibraryTest, NoSchemaOrNoServerIsAClearErrorWithoutThePassword)
{
    try {
        Library::open(root.string(), {}, database->url);
        FAIL() << "opened a server without the schema";
    } catch (const LibraryError& e) {
        EXPECT_NE(std::string(e.what()).find("server init"), std::string::npos) << e.what();
    }
    const std::string url = "host=" + (tmp.path / "nowhere").string()
        + " dbname=lib user=someone password=s3cret-Pw";
    try {
        Library::open(root.string(), {}, url);
        FAIL() << "connected to nothing";
    } catch (const LibraryError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("cannot connect"), std::string::npos) << m;
        EXPECT_NE(m.find("nowhere"), std::string::npos) << m; // names the server
        EXPECT_EQ(m.find("s3cret"), std::string::npos) << m;
    }
    // Hand-worked redactions of both connection-string forms.
    EXPECT_EQ(PgStore::serverName("postgresql://ann:pw@db.lan:5432/mocap"),
        "postgresql://ann:***@db.lan:5432/mocap");
    EXPECT_EQ(PgStore::serverName("host=db password='a b' dbname=m"), "host=db password=*** dbname=m");
    EXPECT_EQ(PgStore::serverName("service=studio"), "service=studio");
}

// Its own server (the shared one serves the other tests): stopped between two edits, the next
// edit fails with a message, and after a restart every acknowledged edit is there.
TEST_F(PgLibraryTest, ServerStoppedMidwayKeepsEveryAcknowledgedEdit)
{
    const fs::path dir = tmp.path / "pg";
    fs::permissions(tmp.path, fs::perms::group_exec | fs::perms::others_exec,
        fs::perm_options::add); // the server's user (uid 65534) reaches its folder
    const std::string script = KEYPOSE_PG_SCRIPT;
    ASSERT_EQ(std::system((script + " start " + dir.string() + " >/dev/null").c_str()), 0);
    const std::string url = test::readFile(dir / "url");
    const std::string trimmed = url.substr(0, url.find('\n'));
    PgStore::initServer(trimmed);
    std::map<int, bool> acknowledged;
    std::string error;
    const std::string bin = "$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -1)";
    const std::string as
        = ::getuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
    auto lib = Library::open(root.string(), {}, trimmed);
    lib->index();
    const std::int64_t id = lib->clips().front().id;
    for (int f = 0; f < 40; ++f) {
        if (f == 20) { // the server goes away (as a crash or an administrator would do it)
            ASSERT_EQ(std::system((as + bin + "/pg_ctl -D " + (dir / "data").string()
                                      + " -m immediate -w stop >/dev/null")
                                      .c_str()),
                0);
        }
        try {
            lib->setOverride(id, f, f % 3 == 0);
            acknowledged[f] = f % 3 == 0;
        } catch (const LibraryError& e) {
            if (error.empty())
                error = e.what();
        }
    }
    EXPECT_EQ(acknowledged.size(), 20u);
    EXPECT_NE(error.find("server host="), std::string::npos) << error;
    EXPECT_NE(error.find("was not stored"), std::string::npos) << error;
    // Restarted (the data folder kept): the same Library reconnects and writes again, and a
    // new connection finds every acknowledged edit, none of the refused ones.
    ASSERT_EQ(std::system((as + bin + "/pg_ctl -D " + (dir / "data").string() + " -l "
                              + (dir / "server.log").string() + " -w -o \"-c listen_addresses='' -k "
                              + dir.string() + "\" start >/dev/null")
                              .c_str()),
        0);
    lib->setOverride(id, 100, true);
    acknowledged[100] = true;
    lib.reset();
    EXPECT_EQ(Library::open(root.string(), {}, trimmed)->edits(id).overrides, acknowledged);
    std::system((script + " stop " + dir.string()).c_str());
}

} // namespace
} // namespace keypose::library
