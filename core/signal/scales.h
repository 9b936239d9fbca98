// The filter bank's scales (METHOD.md step 5).
#pragma once

#include <vector>

namespace keypose {

// f_i = fmax · rf^(i−1), i = 1 … imax, imax the largest i with f_i ≥ fmin.
// Defaults 8 Hz, 0.2 Hz, 0.95 give 72 scales. Throws AnalysisError for bad arguments
// (fmax <= 0, fmin <= 0, fmin > fmax, rf outside (0, 1), or more than 10,000 scales).
std::vector<double> scaleList(double fmax, double fmin, double rf);

}  // namespace keypose
