// The reader registry (issue 15): every clip file in ../shared reaches its reader through it,
// and what loadClip reads through the registry equals what the format's own reader reads.
#include "core/formats/asf_amc.h"
#include "core/formats/bvh.h"
#include "core/formats/c3d.h"
#include "core/formats/fbx.h"
#include "core/formats/gltf.h"
#include "core/formats/reader_registry.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace keypose {
namespace {

namespace fs = std::filesystem;

std::string readerName(const std::string& path)
{
    const ClipReader* r = readerFor(path);
    return r ? r->name : "";
}

void expectSameClip(const Clip& a, const Clip& b)
{
    EXPECT_EQ(a.skeleton.parents, b.skeleton.parents);
    EXPECT_EQ(a.motion.frameTime, b.motion.frameTime);
    ASSERT_EQ(a.motion.values.rows(), b.motion.values.rows());
    ASSERT_EQ(a.motion.values.cols(), b.motion.values.cols());
    EXPECT_TRUE(a.motion.values == b.motion.values);
}

TEST(ReaderRegistry, ExtensionsAndReferences)
{
    EXPECT_EQ(readerName("a/b/07_01.BVH"), "bvh");
    EXPECT_EQ(readerName("07_02.amc"), "asf-amc");
    EXPECT_EQ(readerName("07.asf"), ""); // a skeleton is not a clip
    EXPECT_EQ(readerName("x.glb#Walk"), "gltf");
    EXPECT_EQ(readerName("x.gltf"), "gltf");
    EXPECT_EQ(readerName("walk.fbx#Take 001"), "fbx");
    EXPECT_EQ(readerName("walk.c3d"), "c3d");
    EXPECT_EQ(readerName("notes.txt"), "");
    // '#' belongs to the file name unless it follows the extension of a reader with parts.
    EXPECT_EQ(splitClipReference("walk.fbx#Take 001"),
        (std::pair<std::string, std::string>{ "walk.fbx", "Take 001" }));
    EXPECT_EQ(splitClipReference("Fox.glb#2"), (std::pair<std::string, std::string>{ "Fox.glb", "2" }));
    EXPECT_EQ(splitClipReference("take#3.bvh"),
        (std::pair<std::string, std::string>{ "take#3.bvh", "" }));
    EXPECT_EQ(splitClipReference("a#b.bvh#c"),
        (std::pair<std::string, std::string>{ "a#b.bvh#c", "" }));
    EXPECT_EQ(readerName("take#3.bvh"), "bvh");
    EXPECT_EQ(clipFilePatterns(), "*.bvh *.amc *.c3d *.gltf *.glb *.fbx");
    std::set<std::string> names;
    for (const ClipReader& r : clipReaders()) {
        EXPECT_TRUE(names.insert(r.name).second) << r.name;
        EXPECT_NE(r.read, nullptr) << r.name;
        for (const std::string& ext : r.extensions)
            EXPECT_TRUE(isClipExtension(ext));
    }
    EXPECT_FALSE(isClipExtension(".asf"));
}

TEST(ReaderRegistry, RefusalsSayWhatWasExpected)
{
    try {
        loadClip("/nowhere/07.asf");
        FAIL() << "an .asf was read as a clip";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("found a skeleton (.asf); open the .amc"),
            std::string::npos)
            << e.what();
    }
    try {
        loadClip("/nowhere/clip.trc");
        FAIL() << "a .trc was read";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find(
                      "expected a .bvh, .amc, .c3d, .gltf, .glb, .fbx file, found extension '.trc'"),
            std::string::npos)
            << e.what();
    }
}

// Every clip file shared with the project: the registry names a reader, and loadClip through it
// gives what the format's own function gives (the second path); an .amc's companion is the .asf
// the ASF/AMC reader's own lookup finds.
TEST(ReaderRegistry, EverySharedFileReadsAsItsFormatsReaderReadsIt)
{
    KEYPOSE_REQUIRE_MOCAP("asf-amc", amcDir);
    const fs::path shared = (test::mocapDir() / "..").lexically_normal();
    std::map<std::string, int> seen;
    for (const fs::path& root : { test::mocapDir(), shared / "formats", shared / "mocap-wild" }) {
        if (!fs::exists(root))
            continue;
        for (const auto& entry : fs::recursive_directory_iterator(root)) {
            if (!entry.is_regular_file())
                continue;
            const std::string path = entry.path().string();
            const ClipReader* reader = readerFor(path);
            if (!reader)
                continue;
            SCOPED_TRACE(path);
            const std::string name = reader->name;
            ++seen[name];
            if (name == "bvh" && seen[name] > 12)
                continue; // a dozen BVH files are enough for the comparison
            if (name == "asf-amc") {
                const auto companions = companionFiles(path);
                ASSERT_EQ(companions.size(), 1u);
                EXPECT_EQ(companions[0], findAsfFor(path));
                expectSameClip(loadClip(path), loadAsfAmc(findAsfFor(path), path, 120.0));
                continue;
            }
            EXPECT_TRUE(companionFiles(path).empty());
            Clip direct;
            try {
                direct = name == "bvh" ? loadBvh(path)
                    : name == "c3d"    ? loadC3d(path)
                    : name == "gltf"   ? loadGltf(path, {})
                                       : loadFbx(path, {});
            } catch (const ParseError& e) {
                // A file its reader refuses is refused the same way through the registry.
                try {
                    loadClip(path);
                    ADD_FAILURE() << "the registry read what " << name << " refuses: " << e.what();
                } catch (const ParseError& again) {
                    EXPECT_STREQ(again.what(), e.what());
                }
                continue;
            }
            expectSameClip(loadClip(path), direct);
        }
    }
    EXPECT_GT(seen["bvh"], 12);
    EXPECT_GT(seen["asf-amc"], 3);
    if (test::inCi() || fs::exists(shared / "formats")) {
        EXPECT_GE(seen["fbx"], 9);
        EXPECT_GE(seen["gltf"], 4);
        EXPECT_GE(seen["c3d"], 10);
    }
}

TEST(ReaderRegistry, RateGivenOverridesTheFilesOwn)
{
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_02.amc", amc);
    LoadOptions options;
    options.fps = 60.0;
    EXPECT_DOUBLE_EQ(loadClip(amc.string(), options).motion.frameTime, 1.0 / 60.0);
    EXPECT_DOUBLE_EQ(loadClip(amc.string()).motion.frameTime, 1.0 / 120.0);
}

}  // namespace
}  // namespace keypose
