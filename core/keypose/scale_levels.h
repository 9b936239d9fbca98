// Step 5 of the method: the filter bank's levels (METHOD.md).
#pragma once

#include "core/keypose/analysis.h"

#include <functional>
#include <span>
#include <vector>

namespace keypose {

struct BankLevels {
    std::vector<ScaleLevel> levels;            // minima as file frames, u; `candidate` empty
    std::vector<std::vector<int>> samples;     // the same minima as indices into V
};

// At each scale f: the minima of F[V, f] above the noise floor and u = |F[V,f] − F[V,f/2]|
// there (Eq. 4). A cut-off at or above Nyquist is used unfiltered (one warning). Scales are
// solved in blocks of 8 (16 × N doubles at a time); a series of ≥ 100,000 samples on two
// threads, blocks of 4 each (the same memory, the same results). `betweenBlocks(fraction done)`
// is called on the calling thread before its blocks (the extractor's cancel/progress checkpoint).
BankLevels scaleLevels(std::span<const double> v, const std::vector<double>& hz, double dt,
                       double floor, int firstFrame, Warnings& warnings,
                       const std::function<void(double)>& betweenBlocks = {});

}  // namespace keypose
