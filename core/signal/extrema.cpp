// Local minima of a sampled curve (METHOD.md step 4).
#include "core/signal/extrema.h"

namespace keypose {

std::vector<int> localMinima(std::span<const double> x)
{
    std::vector<int> out;
    const long n = static_cast<long>(x.size());
    if (n < 3)
        return out;
    // Walk the runs of equal values: a run is a minimum when both neighbouring runs exist and
    // are higher. A run touching either end has no neighbour there, so it never qualifies.
    long prevStart = -1;  // start of the previous run (-1: none)
    long start = 0;
    while (start < n) {
        long end = start;
        while (end + 1 < n && x[end + 1] == x[start])
            ++end;
        if (prevStart >= 0 && end + 1 < n && x[start] < x[prevStart] && x[start] < x[end + 1])
            out.push_back(static_cast<int>((start + end) / 2));
        prevStart = start;
        start = end + 1;
    }
    return out;
}

}  // namespace keypose
