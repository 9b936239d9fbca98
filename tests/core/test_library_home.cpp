// A library clip's home (core/library/library_home, issue 15) on a real library of shared clips:
// annotations, note and parameters go to library.db (read back by a second connection), the
// ClipRef's id is used as it is (a ref without one is found by its path), and the pipeline opens
// a clip of a library indexed with non-default parameters with the tile's keyposes without
// running the analysis again (a counting analyser) — and analyses once the file changed.
#include "core/clipdata/clip_pipeline.h"
#include "core/kinematics/role_mapping_store.h"
#include "core/library/library_home.h"
#include "test_support.h"

#include <sys/stat.h>
#include <utime.h>

namespace keypose::library {
namespace {

namespace fs = std::filesystem;

struct LibraryHomeTest : ::testing::Test {
    fs::path tmp, root;
    void SetUp() override
    {
        for (const char* clip : { "bvh/07_01.bvh", "bvh/07_02.bvh" })
            if (!fs::exists(test::mocapDir() / clip)) {
                if (test::inCi())
                    FAIL() << "missing real clips in " << test::mocapDir() << " (CI=true)";
                GTEST_SKIP() << "missing real clips in " << test::mocapDir();
            }
        std::string tmpl = (fs::temp_directory_path() / "keypose-libhome-XXXXXX").string();
        tmp = ::mkdtemp(tmpl.data());
        root = tmp / "lib";
        fs::create_directories(root / "bvh");
        for (const char* clip : { "bvh/07_01.bvh", "bvh/07_02.bvh" })
            fs::copy_file(test::mocapDir() / clip, root / clip);
    }
    void TearDown() override
    {
        std::error_code ec;
        if (!tmp.empty())
            fs::remove_all(tmp, ec);
    }
};

TEST_F(LibraryHomeTest, AnnotationsNoteAndParametersLiveInLibraryDb)
{
    std::shared_ptr<Library> lib = Library::open(root.string());
    IndexOptions options;
    options.jobs = 1;
    lib->index(options);
    LibraryHome home(lib);
    const std::vector<ClipRow> rows = lib->clips();
    ASSERT_EQ(rows.size(), 2u);
    const ClipRef ref = home.refOf(rows[0]);
    ASSERT_TRUE(ref.libraryId);
    EXPECT_EQ(*ref.libraryId, rows[0].id);
    EXPECT_EQ(fs::path(ref.path), root / rows[0].relPath);
    EXPECT_FALSE(home.isFallback(ref, AnnotationKind::Edits));
    EXPECT_NE(home.location(ref, AnnotationKind::Truth).find("library.db"), std::string::npos);

    home.changeEdits(ref, { { 30, true }, { 60, false } });
    GroundTruth truth;
    truth.clip = "07_01.bvh";
    truth.category = "walk";
    truth.madeBy = "a person";
    truth.frames = { 50, 120 };
    home.changeTruth(ref, std::nullopt, truth);
    home.setNote(ref, "left foot drags");

    // A second connection (another process) sees each of them, and the stamp moved for it.
    const std::uint64_t before = home.userDataStamp();
    {
        auto other = Library::open(root.string());
        EXPECT_EQ(other->edits(rows[0].id).overrides,
            (std::map<int, bool> { { 30, true }, { 60, false } }));
        ASSERT_TRUE(other->truth(rows[0].id));
        EXPECT_EQ(other->truth(rows[0].id)->frames, truth.frames);
        EXPECT_EQ(other->clip(rows[0].id)->note, "left foot drags");
        EXPECT_TRUE(other->edits(rows[1].id).empty());
        other->setOverride(rows[0].id, 90, true); // another writer's frame
    }
    EXPECT_NE(home.userDataStamp(), before);
    home.changeEdits(ref, { { 30, std::nullopt } });
    EXPECT_EQ(home.edits(ref).overrides, (std::map<int, bool> { { 60, false }, { 90, true } }));
    EXPECT_EQ(home.note(ref), "left foot drags");
    // Nothing beside the clip (one place per clip).
    EXPECT_FALSE(fs::exists(root / "bvh/07_01.bvh.keypose.json"));
    EXPECT_FALSE(fs::exists(root / "bvh/07_01.bvh.truth.json"));

    // A ref without an id (a CLI argument) is found by its path; one outside is refused.
    EXPECT_EQ(home.idOf(ClipRef((root / rows[1].relPath).string())), rows[1].id);
    EXPECT_THROW(home.idOf(ClipRef((tmp / "elsewhere.bvh").string())), LibraryError);
    EXPECT_TRUE(home.roleMappings());
    EXPECT_EQ(home.load(ref, {}).motion.frameCount(), rows[0].frames);
}

// Issue 15's "Done when": a library indexed with non-default parameters opens each clip with
// the tile's keyposes and without running the analysis again.
TEST_F(LibraryHomeTest, OpensWithTheTilesKeyposesWithoutAnalysingAgain)
{
    std::shared_ptr<Library> lib = Library::open(root.string());
    lib->settings().changeLibraryParams({ { "k", "2.0" }, { "fmin", "0.5" } });
    IndexOptions options;
    options.jobs = 1;
    lib->index(options);
    LibraryHome home(lib);
    int calls = 0;
    PipelineOptions pipeline;
    pipeline.analyse = [&](const Clip& c, const Params& p, const AnalyzeControl& control) {
        ++calls;
        return analyze(c, p, control);
    };
    for (const ClipRow& row : lib->clips()) {
        SCOPED_TRACE(row.relPath);
        ASSERT_TRUE(row.analysed);
        const OpenedClip opened = openClip(home, home.refOf(row), pipeline);
        EXPECT_EQ(calls, 0);
        EXPECT_TRUE(opened.fromCache);
        EXPECT_DOUBLE_EQ(opened.params.k, 2.0);
        EXPECT_EQ(opened.analysis->keyposes, row.automatic);
        // A second path: the engine on the file with those parameters finds the same.
        Params p;
        p.k = 2.0;
        p.fmin = 0.5;
        EXPECT_EQ(analyze(loadClip((root / row.relPath).string()), p).keyposes, row.automatic);
    }
    // Other parameters than the clip's: the cache is not for them.
    const ClipRow first = lib->clips().front();
    const OpenedClip defaults = openClip(home, home.refOf(first), Params {}, pipeline);
    EXPECT_EQ(calls, 1);
    EXPECT_FALSE(defaults.fromCache);
    // The file changed since it was indexed (its mtime): analysed again.
    const std::string path = (root / first.relPath).string();
    struct utimbuf times {
        1'000'000'000, 1'000'000'000
    };
    ASSERT_EQ(::utime(path.c_str(), &times), 0);
    const OpenedClip changed = openClip(home, home.refOf(first), pipeline);
    EXPECT_EQ(calls, 2);
    EXPECT_FALSE(changed.fromCache);
    EXPECT_EQ(changed.analysis->keyposes, first.automatic); // same bytes, same result
}

} // namespace
} // namespace keypose::library
