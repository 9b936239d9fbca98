// An Analysis as bytes for the cache (MessagePack through nlohmann_json) and back. The layout
// follows the struct; a change of Analysis bumps kAnalysisVersion in core/library/indexer.cpp.
#pragma once

#include "core/keypose/analysis.h"

#include <cstdint>
#include <vector>

namespace keypose::library {

std::vector<std::uint8_t> encodeAnalysis(const Analysis& a);
// Throws std::runtime_error on bytes it did not write.
Analysis decodeAnalysis(const std::vector<std::uint8_t>& bytes);

} // namespace keypose::library
