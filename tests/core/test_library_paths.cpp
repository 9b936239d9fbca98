// insideRoot: the one check for every path made from library.db content (issue 14) — hand-worked
// cases, lexical and through links.
#include "core/library/library.h"

#include <filesystem>
#include <gtest/gtest.h>
#include <stdlib.h>

namespace keypose::library {
namespace {

namespace fs = std::filesystem;

TEST(InsideRoot, LexicalCases)
{
    const std::string root = "/srv/library";
    EXPECT_TRUE(insideRoot(root, "bvh/07_01.bvh", false));
    EXPECT_TRUE(insideRoot(root, "a..b/c..bvh", false)); // ".." only as a whole component
    EXPECT_FALSE(insideRoot(root, "", false));
    EXPECT_FALSE(insideRoot(root, "../../x/02_01.bvh", false));
    EXPECT_FALSE(insideRoot(root, "bvh/../../x.bvh", false));
    EXPECT_FALSE(insideRoot(root, "bvh/..", false));
    EXPECT_FALSE(insideRoot(root, "/etc/shadow", false));
    EXPECT_FALSE(insideRoot(root, std::string("bvh/a.bvh\0/../../x", 18), false));
}

TEST(InsideRoot, ResolvedThroughLinks)
{
    char tmpl[] = "/tmp/keypose-inside-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    const fs::path dir = tmpl;
    fs::create_directories(dir / "lib" / "bvh");
    fs::create_directories(dir / "outside");
    fs::create_directory_symlink(dir / "outside", dir / "lib" / "out");
    fs::create_directory_symlink(dir / "lib" / "bvh", dir / "lib" / "in");
    const std::string root = (dir / "lib").string();
    EXPECT_TRUE(insideRoot(root, "bvh/new.bvh")); // need not exist yet
    EXPECT_TRUE(insideRoot(root, "in/x.bvh"));
    EXPECT_FALSE(insideRoot(root, "out/x.bvh"));
    EXPECT_TRUE(insideRoot(root, "out/x.bvh", false)); // lexically fine: only links betray it
    // A root that is itself reached through a link is compared resolved.
    fs::create_directory_symlink(dir / "lib", dir / "alias");
    EXPECT_TRUE(insideRoot((dir / "alias").string(), "bvh/x.bvh"));
    fs::remove_all(dir);
}

} // namespace
} // namespace keypose::library
