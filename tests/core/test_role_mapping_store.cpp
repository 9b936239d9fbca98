// Remembered role mappings: the skeleton signature and the JSON store.
#include "core/formats/clip_loader.h"
#include "core/kinematics/role_mapping_store.h"
#include "test_support.h"

#include <cstdio>
#include <thread>
#include <unistd.h>

namespace keypose {
namespace {

TEST(SkeletonSignature, SameNamesAndHierarchySameSignature)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", a);
    KEYPOSE_REQUIRE_MOCAP("bvh/07_02.bvh", b);
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", c);
    const Skeleton sa = loadClip(a.string()).skeleton;
    const Skeleton sb = loadClip(b.string()).skeleton;
    // Two takes of one subject: the same rig (offsets may differ, the signature does not).
    EXPECT_EQ(skeletonSignature(sa), skeletonSignature(sb));
    EXPECT_NE(skeletonSignature(sa), skeletonSignature(loadClip(c.string()).skeleton));
    Skeleton renamed = sa;
    renamed.names[3] += "x";
    EXPECT_NE(skeletonSignature(renamed), skeletonSignature(sa));
    Skeleton moved = sa;
    moved.parents.back() = 0;
    EXPECT_NE(skeletonSignature(moved), skeletonSignature(sa));
    EXPECT_EQ(skeletonSignature(sa).size(), 16u);
}

TEST(RoleMappingStore, RemembersAcrossInstancesAndForgets)
{
    const auto dir = std::filesystem::temp_directory_path() /
                     ("keypose_store_" + std::to_string(::getpid())) / "nested";
    std::filesystem::remove_all(dir.parent_path());
    {
        RoleMappingStore store(dir);
        EXPECT_FALSE(store.lookup("0123456789abcdef"));
        store.remember("0123456789abcdef", {{"LKnee", "lThigh"}, {"Pelvis", "hip"}});
        store.remember("fedcba9876543210", {{"Head", "Skull"}});
    }
    RoleMappingStore again(dir);
    const auto m = again.lookup("0123456789abcdef");
    ASSERT_TRUE(m);
    EXPECT_EQ(m->at("LKnee"), "lThigh");
    EXPECT_EQ(m->at("Pelvis"), "hip");
    EXPECT_EQ(again.lookup("fedcba9876543210")->at("Head"), "Skull");
    again.remember("0123456789abcdef", {});
    EXPECT_FALSE(again.lookup("0123456789abcdef"));
    EXPECT_TRUE(again.lookup("fedcba9876543210"));
    EXPECT_FALSE(std::filesystem::exists(again.file().string() + ".tmp"));
    // A corrupt file is an error that names it, not a silent loss.
    {
        std::ofstream out(again.file());
        out << "{ not json";
    }
    try {
        again.lookup("x");
        FAIL() << "expected ParseError";
    } catch (const ParseError& e) {
        EXPECT_EQ(e.file(), again.file().string());
    }
    std::filesystem::remove_all(dir.parent_path());
}

// Two stores on one file (as two processes: each its own object, lock and file descriptor)
// remembering different rigs at once: every one of them is kept (main: a whole-file rewrite from
// a stale read, through one shared temporary name, lost some).
TEST(RoleMappingStore, TwoWritersRememberingDifferentRigsBothKeepTheirs)
{
    const auto dir = std::filesystem::temp_directory_path()
        / ("keypose_store_race_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    constexpr int kEach = 40;
    auto writer = [&](int w) {
        RoleMappingStore store(dir);
        for (int i = 0; i < kEach; ++i) {
            char sig[17];
            std::snprintf(sig, sizeof sig, "%08x%08x", w, i);
            store.remember(sig, { { "Head", "head" + std::to_string(i) } });
        }
    };
    std::thread a(writer, 1), b(writer, 2);
    a.join();
    b.join();
    RoleMappingStore reader(dir);
    int kept = 0;
    for (int w = 1; w <= 2; ++w)
        for (int i = 0; i < kEach; ++i) {
            char sig[17];
            std::snprintf(sig, sizeof sig, "%08x%08x", w, i);
            const auto m = reader.lookup(sig);
            kept += m && m->at("Head") == "head" + std::to_string(i);
        }
    EXPECT_EQ(kept, 2 * kEach);
    int temporaries = 0;
    for (const auto& f : std::filesystem::directory_iterator(dir))
        temporaries += f.path().filename().string().find(".tmp") != std::string::npos;
    EXPECT_EQ(temporaries, 0);
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace keypose
