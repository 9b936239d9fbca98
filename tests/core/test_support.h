// Helpers shared by the core tests: where the real clips are, and how to fail without them.
#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace keypose::test {

// The shared mocap folder: $KEYPOSE_MOCAP_DIR, else the build's default (../shared/mocap).
inline std::filesystem::path mocapDir()
{
    if (const char* env = std::getenv("KEYPOSE_MOCAP_DIR"); env && *env)
        return env;
    return KEYPOSE_DEFAULT_MOCAP_DIR;
}

inline bool inCi()
{
    const char* ci = std::getenv("CI");
    return ci && std::string(ci) == "true";
}

inline std::filesystem::path testDataDir() { return KEYPOSE_TEST_DATA_DIR; }

// The whole file as bytes (empty if it cannot be read).
inline std::string readFile(const std::filesystem::path& p)
{
    std::ifstream f(p, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// Writes `bytes` to `p`, replacing it.
inline void writeFile(const std::filesystem::path& p, const std::string& bytes)
{
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f << bytes;
}

// A temporary folder (mkdtemp) removed with everything in it at the end of the test.
struct TempDir {
    std::filesystem::path path;
    TempDir()
    {
        std::string tmpl = (std::filesystem::temp_directory_path() / "keypose-test-XXXXXX").string();
        path = ::mkdtemp(tmpl.data());
    }
    ~TempDir()
    {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
};

// A GoogleTest-safe name (letters, digits, '_') from a clip path: "bvh/07_01.bvh" -> "07_01".
inline std::string testName(const std::string& path)
{
    std::string out = std::filesystem::path(path).stem().string();
    for (char& c : out)
        if (!std::isalnum(static_cast<unsigned char>(c)))
            c = '_';
    return out;
}

// Path of a real clip, e.g. mocapFile("bvh/07_01.bvh"). Without the data folder the test is
// skipped locally and fails under CI=true.
#define KEYPOSE_REQUIRE_MOCAP(relative, var)                                                \
    const std::filesystem::path var = ::keypose::test::mocapDir() / (relative);             \
    if (!std::filesystem::exists(var)) {                                                    \
        if (::keypose::test::inCi())                                                        \
            FAIL() << "missing real clip " << var << " (CI=true: the data folder is required)"; \
        GTEST_SKIP() << "missing real clip " << var;                                        \
    }

}  // namespace keypose::test
