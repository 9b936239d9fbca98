// The analysis as JSON (docs/formats.md documents every field).
#pragma once

#include "core/keypose/analysis.h"

#include <nlohmann/json.hpp>

namespace keypose {

// full = true adds V and the per-scale minima/u (not the F[V,f] curves: use filteredSpeed).
nlohmann::json toJson(const Analysis& analysis, bool full = false);

}  // namespace keypose
