// Remembered role mappings: the skeleton signature and the JSON store.
#include "core/formats/clip_loader.h"
#include "core/kinematics/role_mapping_store.h"
#include "test_support.h"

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

}  // namespace
}  // namespace keypose
