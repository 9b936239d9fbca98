// Ward clustering of 1-D intensities with Mojena's Stopping Rule One (METHOD.md step 8).
#pragma once

#include <span>
#include <string>
#include <vector>

namespace keypose {

struct WardMojena {
    std::vector<int> labels;           // cluster per input value, 0 … clusters−1
    std::vector<double> fusionLevels;  // α_1 ≤ … ≤ α_{n−1}: Lance–Williams values on squared distances
    double threshold = 0.0;            // mean(α) + k·sd(α), NaN when undefined (n < 3)
    int stopStage = 0;                 // j: fusions performed; clusters = n − j
    int clusters = 0;
    std::string note;                  // why one cluster, when it is one
};

// α_j are the squared-distance Lance–Williams fusion levels (= 2 × the increase in within-cluster
// sum of squares; the square of scipy's ward height). Rule: the first j with
// α_{j+1} > mean(α) + k·sd(α) (sample sd over all n−1 levels); the partition after j fusions.
// No level exceeds: one cluster. n < 3: one cluster, threshold NaN.
WardMojena wardMojena(std::span<const double> values, double k = 2.75);

}  // namespace keypose
