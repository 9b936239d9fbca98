// Local minima of a sampled curve (METHOD.md step 4).
#pragma once

#include <span>
#include <vector>

namespace keypose {

// Indices of strict local minima. A flat bottom (a run of equal values whose neighbouring runs
// are both higher) counts once, at its middle (lower middle for an even run). The two end
// samples, and runs touching an end, are never minima.
//
// With a noise floor (docs/method.md, "Noise floor"), every value within ±floor of zero counts
// as zero: a stretch that stays that close to zero is one flat run (one minimum at its middle
// when both sides rise above it, none when it touches an end), so roundoff in a motionless
// stretch never makes minima. Values farther from zero, negative ones included (the HP trend
// of a speed undershoots), are compared as they are. floor = 0 is the plain rule.
std::vector<int> localMinima(std::span<const double> x, double floor = 0.0);

}  // namespace keypose
