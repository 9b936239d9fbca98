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
    // One pass over the runs of equal values (values within the floor of zero read as zero),
    // each sample read once: a run is a minimum when both neighbouring runs exist and are
    // higher. The first run has no left neighbour and the last none on the right (a run
    // touching either end never qualifies).
    auto at = [floor](double v) { return std::abs(v) <= floor ? 0.0 : v; };
    double runValue = at(x[0]);
    double previous = 0.0;
    bool hasPrevious = false;
    long runStart = 0;
    for (long i = 1; i < n; ++i) {
        const double v = at(x[i]);
        if (v == runValue)
            continue;
        if (hasPrevious && runValue < previous && runValue < v)
            out.push_back(static_cast<int>((runStart + i - 1) / 2));
        previous = runValue;
        hasPrevious = true;
        runValue = v;
        runStart = i;
    }
    return out;
}

}  // namespace keypose
