// libFuzzer harness: keypose::fuzz::roleMappingsInput (tests/fuzz/targets.h) on arbitrary bytes.
// The body is shared with the corpus regression test (tests/core/test_fuzz_corpus.cpp).
#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    keypose::fuzz::roleMappingsInput(data, size);
    return 0;
}
