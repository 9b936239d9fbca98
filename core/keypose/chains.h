// Steps 6–7 of the method: chains of minima down the scales and intensities (METHOD.md).
#pragma once

#include "core/keypose/analysis.h"

#include <span>
#include <vector>

namespace keypose {

// The bound on one link between scale f_{i−1} (or the candidates) and f_i, in samples:
// a quarter of the period of f_i (docs/method.md, "Correspondence").
int linkBound(double hz, double dt);

// Links the candidates (indices into V) to the minima of every level in turn (levelSamples[i],
// indices into V; levels[i] holds the same minima as frames with their u): matchLevels with
// the bound above. Sets levels[i].candidate, appends each candidate's chain and sums its
// intensity U(c) = Σ_i u_i(chain_i(c)) (Eq. 5). Returns the number of minima whose link the
// bound changed (0 on most clips).
int buildChains(std::span<const int> candidateSamples,
                const std::vector<std::vector<int>>& levelSamples, std::vector<ScaleLevel>& levels,
                std::vector<Candidate>& candidates, double dt);

}  // namespace keypose
