// Where a folder clip's data lives (core/clipdata, issue 15): the folder home against hand-made
// sidecar files, the per-user fallback for a read-only folder (a probe, and for real as an
// unprivileged user: keypose_folder_home_unprivileged), the demo home, and the pipeline's steps
// with a counting analyser on a real clip.
#include "core/clipdata/clip_pipeline.h"
#include "core/clipdata/demo_home.h"
#include "core/clipdata/folder_home.h"
#include "core/clipdata/per_user.h"
#include "core/kinematics/role_mapping_store.h"
#include "core/model/demo_clip.h"
#include "test_support.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

namespace keypose {
namespace {

namespace fs = std::filesystem;

void writeText(const fs::path& path, const std::string& text)
{
    std::ofstream(path, std::ios::binary) << text;
}

nlohmann::json readJson(const fs::path& path)
{
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

FolderHomeOptions homeOptions(const fs::path& perUserRoot,
    std::function<bool(const std::string&)> writable = {},
    std::shared_ptr<RoleMappingStore> mappings = {})
{
    FolderHomeOptions options;
    options.perUserRoot = perUserRoot.string();
    options.writable = std::move(writable);
    options.mappings = std::move(mappings);
    return options;
}

GroundTruth marks(std::vector<int> frames)
{
    GroundTruth t;
    t.clip = "walk.bvh";
    t.category = "walk";
    t.madeBy = "a person";
    t.frames = std::move(frames);
    return t;
}

struct FolderHomeTest : ::testing::Test {
    fs::path tmp;
    void SetUp() override
    {
        std::string tmpl = (fs::temp_directory_path() / "keypose-home-XXXXXX").string();
        tmp = ::mkdtemp(tmpl.data());
    }
    void TearDown() override
    {
        std::error_code ec;
        fs::permissions(tmp / "ro", fs::perms::owner_all, ec);
        fs::remove_all(tmp, ec);
    }
};

TEST_F(FolderHomeTest, ReadsAndWritesHandMadeSidecarsBesideTheClip)
{
    const fs::path clip = tmp / "walk.bvh";
    writeText(tmp / "walk.bvh.keypose.json",
        R"({"format": "keypose-edits", "version": 1, "clip": "walk.bvh",)"
        R"( "added": [12], "removed": [40, 41]})");
    writeText(tmp / "walk.bvh.truth.json",
        R"({"format": "keypose-truth", "version": 1, "clip": "walk.bvh", "category": "walk",)"
        R"( "made_by": "a person", "frames": [10, 30, 50]})");
    FolderHome home(homeOptions(tmp / "per-user", [](const std::string&) { return true; }));
    const ClipRef ref(clip.string());
    EXPECT_FALSE(home.isFallback(ref, AnnotationKind::Edits));
    EXPECT_EQ(home.location(ref, AnnotationKind::Edits), (tmp / "walk.bvh.keypose.json").string());
    EXPECT_EQ(home.location(ref, AnnotationKind::Truth), (tmp / "walk.bvh.truth.json").string());
    const KeyposeEdits edits = home.edits(ref);
    EXPECT_EQ(
        edits.overrides, (std::map<int, bool> { { 12, true }, { 40, false }, { 41, false } }));
    ASSERT_TRUE(home.truth(ref));
    EXPECT_EQ(home.truth(ref)->frames, (std::vector<int> { 10, 30, 50 }));

    // Only the frames named change; the file read as JSON, not through the home's reader.
    home.changeEdits(ref, { { 41, std::nullopt }, { 70, true } });
    const nlohmann::json doc = readJson(tmp / "walk.bvh.keypose.json");
    EXPECT_EQ(doc["added"], nlohmann::json({ 12, 70 }));
    EXPECT_EQ(doc["removed"], nlohmann::json({ 40 }));
    EXPECT_EQ(doc["clip"], "walk.bvh");

    // Truth: the change from base to local applied to what is stored now (another writer
    // added 50 → 60 meanwhile is kept).
    GroundTruth base = *home.truth(ref), local = base;
    local.frames = { 10, 30, 50, 90 };
    writeText(tmp / "walk.bvh.truth.json",
        R"({"format": "keypose-truth", "version": 1, "clip": "walk.bvh", "category": "walk",)"
        R"( "made_by": "a person", "frames": [10, 30, 50, 60]})");
    home.changeTruth(ref, base, local);
    EXPECT_EQ(
        readJson(tmp / "walk.bvh.truth.json")["frames"], nlohmann::json({ 10, 30, 50, 60, 90 }));
    // No marks left removes the file.
    home.changeTruth(ref, *home.truth(ref), marks({}));
    EXPECT_FALSE(fs::exists(tmp / "walk.bvh.truth.json"));
    EXPECT_FALSE(fs::exists(tmp / "per-user"));
    EXPECT_THROW(home.setNote(ref, "x"), std::runtime_error);
}

TEST_F(FolderHomeTest, ReadOnlyFolderUsesTheOnePerUserScheme)
{
    fs::create_directories(tmp / "ro");
    const fs::path clip = tmp / "ro" / "walk.bvh";
    writeText(tmp / "ro" / "walk.bvh.keypose.json", // shipped with the clip
        R"({"format": "keypose-edits", "version": 1, "clip": "walk.bvh", "added": [7], "removed": []})");
    const fs::path root = tmp / "per-user";
    FolderHome home(
        homeOptions(root, [&](const std::string& f) { return fs::path(f) != tmp / "ro"; }));
    const ClipRef ref(clip.string());
    ASSERT_TRUE(home.isFallback(ref, AnnotationKind::Edits));
    // <root>/<clip name>-<16 hex digits of XXH3-64 of the absolute path>.keypose.json
    char hex[17];
    const std::string abs = clip.string();
    std::snprintf(hex, sizeof hex, "%016llx",
        static_cast<unsigned long long>(XXH3_64bits(abs.data(), abs.size())));
    const fs::path expected = root / ("walk.bvh-" + std::string(hex) + ".keypose.json");
    EXPECT_EQ(home.location(ref, AnnotationKind::Edits), expected.string());
    EXPECT_EQ(home.location(ref, AnnotationKind::Truth),
        (root / ("walk.bvh-" + std::string(hex) + ".truth.json")).string());
    EXPECT_EQ(home.edits(ref).overrides, (std::map<int, bool> { { 7, true } })); // shipped one
    home.changeEdits(ref, { { 90, false } });
    EXPECT_EQ(readJson(expected)["added"], nlohmann::json({ 7 }));
    EXPECT_EQ(readJson(expected)["removed"], nlohmann::json({ 90 }));
    EXPECT_EQ(readJson(tmp / "ro" / "walk.bvh.keypose.json")["removed"], nlohmann::json::array());
    // The default root is the XDG data folder's, as the library's read-only fallback.
    EXPECT_EQ(perUserAnnotationFolder(), perUserBase().folder + "/annotations");
}

// For real: a folder this user cannot write (run as nobody by ctest; root writes anywhere).
TEST_F(FolderHomeTest, RealReadOnlyFolder)
{
    if (::geteuid() == 0)
        GTEST_SKIP() << "root ignores permissions; keypose_folder_home_unprivileged runs this";
    fs::create_directories(tmp / "ro");
    const fs::path clip = tmp / "ro" / "walk.bvh";
    writeText(clip, "HIERARCHY\n");
    ASSERT_EQ(::chmod((tmp / "ro").c_str(), 0555), 0);
    FolderHome home(homeOptions(tmp / "per-user"));
    const ClipRef ref(clip.string());
    ASSERT_TRUE(home.isFallback(ref, AnnotationKind::Edits));
    ASSERT_TRUE(home.isFallback(ref, AnnotationKind::Truth));
    home.changeEdits(ref, { { 3, true } });
    home.changeTruth(ref, std::nullopt, marks({ 5, 9 }));
    EXPECT_FALSE(fs::exists(tmp / "ro" / "walk.bvh.keypose.json"));
    EXPECT_FALSE(fs::exists(tmp / "ro" / "walk.bvh.truth.json"));
    EXPECT_EQ(readJson(home.location(ref, AnnotationKind::Edits))["added"], nlohmann::json({ 3 }));
    EXPECT_EQ(
        readJson(home.location(ref, AnnotationKind::Truth))["frames"], nlohmann::json({ 5, 9 }));
    // A folder home for a writable folder that the user cannot write says so.
    FolderHome pretend(homeOptions(tmp / "per-user", [](const std::string&) { return true; }));
    try {
        pretend.changeEdits(ref, { { 4, true } });
        FAIL() << "wrote into a read-only folder";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
    }
}

TEST(DemoHome, KeepsAnnotationsInMemoryAndLoadsTheDemoClip)
{
    DemoHome home;
    const ClipRef demo;
    EXPECT_TRUE(demo.isDemo());
    const Clip clip = home.load(demo, {});
    EXPECT_EQ(clip.motion.frameCount(), makeDemoClip().motion.frameCount());
    EXPECT_EQ(home.location(demo, AnnotationKind::Edits), "");
    home.changeEdits(demo, { { 4, true } });
    home.changeEdits(demo, { { 8, false } });
    EXPECT_EQ(home.edits(demo).overrides, (std::map<int, bool> { { 4, true }, { 8, false } }));
    EXPECT_FALSE(home.cachedAnalysis(demo, {}));
}

// The pipeline: one analysis per open without a cache, the remembered mapping applied (the one
// lookup), the frame rate asked for, and the upright copy only when asked.
TEST_F(FolderHomeTest, PipelineCountsAnalysesAndAppliesTheRememberedMapping)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", source);
    const std::string path = source.string();
    auto mappings = std::make_shared<RoleMappingStore>(tmp / "mappings");
    FolderHome home(homeOptions(tmp / "per-user", {}, mappings));
    const ClipRef ref(path);
    const Clip probe = loadClip(path);
    ASSERT_GE(probe.skeleton.find("head"), 0);
    const std::map<std::string, std::string> mapping { { "Head", "head" } };
    mappings->remember(skeletonSignature(probe.skeleton), mapping);

    int calls = 0;
    Params seen;
    PipelineOptions options;
    options.analyse = [&](const Clip& c, const Params& p, const AnalyzeControl& control) {
        ++calls;
        seen = p;
        return analyze(c, p, control);
    };
    Params params;
    params.fps = 60;
    const OpenedClip opened = openClip(home, ref, params, options);
    EXPECT_EQ(calls, 1);
    EXPECT_FALSE(opened.fromCache);
    EXPECT_EQ(seen.roleMap, mapping);
    EXPECT_EQ(opened.params.roleMap, mapping);
    EXPECT_NEAR(1.0 / opened.clip->motion.frameTime, 60.0, 1e-9);
    EXPECT_FALSE(opened.drawClip);
    // The same analysis as analysing the clip by hand (a second path).
    LoadOptions at60;
    at60.fps = 60.0;
    const Clip byHand = loadClip(path, at60);
    Params withMap = params;
    withMap.roleMap = mapping;
    EXPECT_EQ(opened.analysis->keyposes, analyze(byHand, withMap).keyposes);
    // A mapping of the clip's own wins over the remembered one.
    Params own;
    own.roleMap = { { "Head", "neck" } };
    EXPECT_EQ(mappingStep(home, own, probe).roleMap, own.roleMap);
    options.upright = true;
    EXPECT_TRUE(openClip(home, ref, options).drawClip);
    EXPECT_EQ(calls, 2);
}

} // namespace
} // namespace keypose
