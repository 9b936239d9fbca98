// The analysis as JSON (docs/formats.md documents every field).
#pragma once

#include "core/keypose/analysis.h"

#include <nlohmann/json.hpp>
#include <ostream>

namespace keypose {

// full = true adds V and the per-scale minima/u (not the F[V,f] curves: use filteredSpeed).
nlohmann::json toJson(const Analysis& analysis, bool full = false);

// The same document written straight to `out`, one candidate at a time: an hour-long clip has
// ~30,000 candidates with 72-link chains, whose JSON tree alone would take ~600 MB.
void writeJson(std::ostream& out, const Analysis& analysis, bool full = false);

}  // namespace keypose
