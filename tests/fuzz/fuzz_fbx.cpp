// libFuzzer harness: keypose::fuzz::fbxInput (tests/fuzz/targets.h) on arbitrary bytes: parseFbx
// must return a clip or throw ParseError, never crash, hang or exhaust memory. The body is shared
// with the corpus regression test (tests/core/test_fuzz_corpus.cpp).
#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    keypose::fuzz::fbxInput(data, size);
    return 0;
}
