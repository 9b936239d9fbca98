// The fuzz corpus as a regression test: every file in tests/data/fuzz/<harness>/ goes through
// the same function the libFuzzer harness calls (tests/fuzz/targets.h), in the normal GCC
// builds too (Release and ASan/UBSan in .ci/run). A file may make the reader throw only its
// documented exception type, which the function catches; anything that escapes is a failure.
#include "tests/core/test_support.h"
#include "tests/fuzz/targets.h"

#include <algorithm>
#include <filesystem>
#include <vector>

namespace keypose {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> corpus(const char* target)
{
    std::vector<fs::path> files;
    const fs::path dir = test::testDataDir() / "fuzz" / target;
    if (fs::is_directory(dir))
        for (const auto& d : fs::directory_iterator(dir))
            if (d.is_regular_file())
                files.push_back(d.path());
    std::sort(files.begin(), files.end());
    return files;
}

class FuzzCorpus : public ::testing::TestWithParam<fuzz::Target> { };

TEST_P(FuzzCorpus, EveryFileReturnsOrThrowsOnlyTheDocumentedErrors)
{
    const fuzz::Target target = GetParam();
    const std::vector<fs::path> files = corpus(target.name);
    // Hand-made seeds plus what the fuzzer kept (libFuzzer -merge=1): never a near-empty folder.
    ASSERT_GE(files.size(), 10u) << "tests/data/fuzz/" << target.name;
    for (const fs::path& file : files) {
        const std::string bytes = test::readFile(file);
        try {
            target.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
        } catch (const std::exception& e) {
            ADD_FAILURE() << file.filename().string() << ": " << e.what();
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Harnesses, FuzzCorpus, ::testing::ValuesIn(fuzz::kTargets),
    [](const ::testing::TestParamInfo<fuzz::Target>& info) {
        return std::string(info.param.name);
    });

} // namespace
} // namespace keypose
