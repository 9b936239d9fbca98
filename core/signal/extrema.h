// Local minima of a sampled curve (METHOD.md step 4).
#pragma once

#include <span>
#include <vector>

namespace keypose {

// Indices of strict local minima. A flat bottom (a run of equal values whose neighbouring runs
// are both higher) counts once, at its middle (lower middle for an even run). The two end
// samples, and runs touching an end, are never minima.
std::vector<int> localMinima(std::span<const double> x);

}  // namespace keypose
