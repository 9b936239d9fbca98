// Steps 8–9 of the method: clustering of the intensities and selection (METHOD.md).
#pragma once

#include "core/keypose/analysis.h"

#include <vector>

namespace keypose {

// Ward + Mojena (k) on the candidates' intensities; deletes the cluster holding the lowest
// intensity (the first such candidate in time order) and marks the rest as keyposes. One
// cluster: every candidate with U > 0 is kept, with a "one-cluster" warning. Sets each
// candidate's cluster, keypose flag and rank (descending intensity, ties by earlier frame).
Clustering selectKeyposes(std::vector<Candidate>& candidates, double k, Warnings& warnings);

}  // namespace keypose
