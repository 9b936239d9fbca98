// The bodies of the libFuzzer harnesses as plain functions, shared by the fuzz binaries
// (tests/fuzz/fuzz_*.cpp, clang + -fsanitize=fuzzer) and the corpus regression test
// (tests/core/test_fuzz_corpus.cpp, every build). Each feeds bytes to one reader and catches
// only the exception types that reader documents; anything else escapes (a crash under libFuzzer,
// a failure in the test), and so does a broken invariant (FuzzInvariantError).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace keypose::fuzz {

// An input made a reader return something it promises never to return.
class FuzzInvariantError : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

// truthFromJsonText (ParseError); what it returns writes and reads back equal, and scores
// against fixed detections (AnalysisError).
void truthInput(const std::uint8_t* data, std::size_t size);
// editsFromJsonText (ParseError); what it returns writes and reads back equal.
void editsInput(const std::uint8_t* data, std::size_t size);
// roleMappingsFromJsonText (ParseError); every mapping it returns given to findRoles on the demo
// skeleton (AnalysisError).
void roleMappingsInput(const std::uint8_t* data, std::size_t size);
// parseEditScript (ParseError); each command's fields within the grammar.
void editScriptInput(const std::uint8_t* data, std::size_t size);
// analyze() on a skeleton and motion made from the bytes (finite, NaN, inf, huge, denormal
// values; frame count ≤ 256, frame time from the bytes), with parameters from the bytes
// (Params::set, AnalysisError); its keyposes lie inside the clip.
void analyzeInput(const std::uint8_t* data, std::size_t size);
// parseFbx (ParseError), binary or ASCII by the bytes' magic; what it returns has one row per
// frame, a column per channel, every value finite, and FK of its first and last rows runs.
void fbxInput(const std::uint8_t* data, std::size_t size);

struct Target {
    const char* name; // the harness and its corpus folder, tests/data/fuzz/<name>
    void (*run)(const std::uint8_t*, std::size_t);
};
inline constexpr Target kTargets[] = {
    { "fuzz_truth", truthInput },
    { "fuzz_edits", editsInput },
    { "fuzz_role_mappings", roleMappingsInput },
    { "fuzz_edit_script", editScriptInput },
    { "fuzz_analyze", analyzeInput },
    { "fuzz_fbx", fbxInput },
};

} // namespace keypose::fuzz
