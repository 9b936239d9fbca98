#include "core/keypose/chains.h"

#include "core/keypose/matching.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace keypose {

int linkBound(double hz, double dt)
{
    constexpr double kPeriods = 0.25;
    return std::max(1, static_cast<int>(std::ceil(kPeriods / hz / dt)));
}

int buildChains(std::span<const int> candidateSamples,
                const std::vector<std::vector<int>>& levelSamples, std::vector<ScaleLevel>& levels,
                std::vector<Candidate>& candidates, double dt)
{
    int changed = 0;
    std::vector<int> previous(candidateSamples.begin(), candidateSamples.end());
    std::vector<int> previousOwner(candidateSamples.size());
    std::iota(previousOwner.begin(), previousOwner.end(), 0);
    for (std::size_t i = 0; i < levels.size(); ++i) {
        ScaleLevel& level = levels[i];
        const std::vector<int> link =
            matchLevels(previous, levelSamples[i], linkBound(level.hz, dt), &changed);
        level.candidate.assign(link.size(), -1);
        for (std::size_t m = 0; m < link.size(); ++m) {
            if (link[m] < 0 || previousOwner[link[m]] < 0)
                continue;
            const int owner = previousOwner[link[m]];
            level.candidate[m] = owner;
            Candidate& c = candidates[owner];
            c.intensity += level.u[m];
            c.chain.push_back({static_cast<int>(i) + 1, level.hz, level.minima[m], level.u[m]});
        }
        previous = levelSamples[i];
        previousOwner = level.candidate;
    }
    return changed;
}

}  // namespace keypose
