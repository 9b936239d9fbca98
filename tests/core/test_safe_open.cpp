// Every reader of an input file refuses a FIFO (or device) in its place with a ParseError naming
// the file, instead of blocking in open() until some writer appears (issue 14). A watchdog
// bounds each call: if it is still blocked after kHang it opens the FIFO for writing (so the
// reader gets end of file) and the test fails — no timing is asserted, only "did not block".
#include "core/evaluation/truth.h"
#include "core/formats/asf_amc.h"
#include "core/formats/bvh.h"
#include "core/formats/clip_loader.h"
#include "core/formats/safe_open.h"
#include "core/keypose/edits.h"
#include "core/kinematics/role_mapping_store.h"
#include "tests/core/test_support.h"

#include <chrono>
#include <fcntl.h>
#include <filesystem>
#include <functional>
#include <future>
#include <sys/stat.h>
#include <unistd.h>

namespace keypose {
namespace {

namespace fs = std::filesystem;
constexpr auto kHang = std::chrono::seconds(30); // far beyond any read here: reaching it is a hang

class SafeOpen : public ::testing::Test {
protected:
    void SetUp() override
    {
        char tmpl[] = "/tmp/keypose-safe-open-XXXXXX";
        ASSERT_NE(::mkdtemp(tmpl), nullptr);
        m_dir = tmpl;
    }
    void TearDown() override { fs::remove_all(m_dir); }

    fs::path fifo(const std::string& name)
    {
        const fs::path p = m_dir / name;
        EXPECT_EQ(::mkfifo(p.c_str(), 0644), 0);
        return p;
    }

    // Runs `read` on a worker; returns its error message ("" if it did not throw). Fails the
    // test (after unblocking it) when the call is still blocked after kHang.
    std::string errorOf(const fs::path& fifoPath, const std::function<void()>& read)
    {
        auto result = std::async(std::launch::async, [read]() -> std::string {
            try {
                read();
            } catch (const std::exception& e) {
                return e.what();
            }
            return {};
        });
        if (result.wait_for(kHang) != std::future_status::ready) {
            const int w = ::open(fifoPath.c_str(), O_WRONLY | O_NONBLOCK);
            if (w >= 0)
                ::close(w);
            ADD_FAILURE() << fifoPath << ": the reader blocked on a FIFO";
        }
        return result.get();
    }

    fs::path m_dir;
};

TEST_F(SafeOpen, LoadBvhRefusesAFifo)
{
    const fs::path p = fifo("clip.bvh");
    const std::string e = errorOf(p, [&] { loadBvh(p.string()); });
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find("expected a regular file, found a FIFO"), std::string::npos) << e;
}

TEST_F(SafeOpen, LoadClipRefusesAFifoAmcAndAFifoAsf)
{
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07.asf", asf);
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_02.amc", amc);
    const fs::path amcFifo = fifo("07_02.amc");
    fs::copy_file(asf, m_dir / "07.asf");
    std::string e = errorOf(amcFifo, [&] { loadClip(amcFifo.string()); });
    EXPECT_NE(e.find("07_02.amc: error: expected a regular file, found a FIFO"), std::string::npos)
        << e;
    const fs::path asfFifo = fifo("other.asf");
    e = errorOf(asfFifo, [&] { loadAsfAmc(asfFifo.string(), amc.string()); });
    EXPECT_NE(e.find("other.asf: error: expected a regular file, found a FIFO"), std::string::npos)
        << e;
}

TEST_F(SafeOpen, SidecarTruthAndMappingsRefuseAFifo)
{
    const fs::path side = fifo("clip.bvh.keypose.json");
    std::string e = errorOf(side, [&] { loadEdits(side.string()); });
    EXPECT_NE(e.find("found a FIFO"), std::string::npos) << e;
    const fs::path truth = fifo("clip.bvh.truth.json");
    e = errorOf(truth, [&] { loadTruth(truth.string()); });
    EXPECT_NE(e.find("found a FIFO"), std::string::npos) << e;
    const fs::path mappings = fifo("role_mappings.json");
    e = errorOf(mappings, [&] { RoleMappingStore(m_dir.string()).lookup("x"); });
    EXPECT_NE(e.find("found a FIFO"), std::string::npos) << e;
}

TEST_F(SafeOpen, AbsentOrTooLongSidecarIsNoEdits)
{
    // A 255-byte clip name: its sidecar name (255 + 12 bytes) cannot exist; not an error.
    const std::string longName = std::string(251, 'a') + ".bvh";
    EXPECT_TRUE(loadEdits(sidecarPath((m_dir / longName).string())).empty());
    EXPECT_TRUE(loadEdits((m_dir / "absent.keypose.json").string()).empty());
}

TEST_F(SafeOpen, ReadsARegularFileWholeAndRefusesAFolder)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", clip);
    EXPECT_EQ(readRegularFile(clip.string()), test::readFile(clip));
    try {
        readRegularFile(m_dir.string());
        ADD_FAILURE() << "a folder was read";
    } catch (const ParseError& e) {
        EXPECT_EQ(e.message(), "expected a regular file, found a folder");
    }
}

TEST_F(SafeOpen, NoFollowRefusesALink)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/07_01.bvh", clip);
    fs::create_symlink(clip, m_dir / "link.bvh");
    EXPECT_EQ(readRegularFile((m_dir / "link.bvh").string()), test::readFile(clip));
    try {
        readRegularFile((m_dir / "link.bvh").string(), OpenFlags { true });
        ADD_FAILURE() << "a link was followed";
    } catch (const ParseError& e) {
        EXPECT_EQ(e.message(), "expected a regular file, found a symlink");
    }
}

// Names read from a file appear in messages only as a short excerpt with non-printable bytes
// replaced: a bone name of 200 bytes with an escape sequence.
TEST_F(SafeOpen, FileContentInMessagesIsAShortEscapedExcerpt)
{
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07.asf", asf);
    std::string text = test::readFile(asf);
    const std::string bone = "\x1b[31m" + std::string(200, 'z');
    // The second bone named twice: "expected unique bone names, found '…' a second time".
    const auto first = text.find("name lfemur");
    ASSERT_NE(first, std::string::npos);
    text.replace(first, 11, "name " + bone);
    const auto second = text.find("name rfemur");
    ASSERT_NE(second, std::string::npos);
    text.replace(second, 11, "name " + bone);
    try {
        parseAsf(text, "x.asf");
        ADD_FAILURE() << "a duplicate bone was accepted";
    } catch (const ParseError& e) {
        const std::string m = e.message();
        EXPECT_EQ(m.find('\x1b'), std::string::npos) << m;
        EXPECT_EQ(m.find(std::string(41, 'z')), std::string::npos) << m;
        EXPECT_NE(m.find("a second time"), std::string::npos) << m;
    }
}

} // namespace
} // namespace keypose
