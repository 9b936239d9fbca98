// Local minima of a sampled curve (METHOD.md step 4).
#include "core/signal/extrema.h"

#include <cmath>

namespace keypose {

std::vector<int> localMinima(std::span<const double> x, double floor)
{
    std::vector<int> out;
    const long n = static_cast<long>(x.size());
    if (n < 3)
        return out;
    // Walk the runs of equal values (values within the floor of zero read as zero): a run is a
    // minimum when both neighbouring runs exist and are higher. A run touching either end has no
    // neighbour there, so it never qualifies.
    auto at = [&](long i) { return std::abs(x[i]) <= floor ? 0.0 : x[i]; };
    long prevStart = -1;  // start of the previous run (-1: none)
    long start = 0;
    while (start < n) {
        const double value = at(start);
        long end = start;
        while (end + 1 < n && at(end + 1) == value)
            ++end;
        if (prevStart >= 0 && end + 1 < n && value < at(prevStart) && value < at(end + 1))
            out.push_back(static_cast<int>((start + end) / 2));
        prevStart = start;
        start = end + 1;
    }
    return out;
}

}  // namespace keypose
