// Correspondence of minima between adjacent scales (METHOD.md step 6, paper Fig. 3).
#pragma once

#include <limits>
#include <span>
#include <vector>

namespace keypose {

// Monotone, one-to-one matching of `coarse` minima to `fine` minima (both sorted frame lists):
// the number of matches is maximal (min of the two sizes: a skip costs more than any time
// difference) and, among those, the total |time difference| is minimal. Dynamic programming,
// O(n·m). Ties go to the earliest fine index. Returns, per coarse minimum, the index into
// `fine` it is linked to, or -1 when it is dropped.
//
// maxGap bounds the time a link may span (docs/method.md, "Correspondence"). When the optimum
// above has a link longer than maxGap, the matching is redone with links allowed only within
// maxGap: the most links, then the least total |Δ|; minima with no partner that near start
// (coarse) or end (fine) a chain. The number of coarse minima whose link the bound changed is
// added to *changed.
std::vector<int> matchLevels(std::span<const int> fine, std::span<const int> coarse,
                             int maxGap = std::numeric_limits<int>::max(), int* changed = nullptr);

}  // namespace keypose
