#include "core/keypose/selection.h"

#include "core/keypose/ward_mojena.h"

#include <algorithm>
#include <numeric>

namespace keypose {

Clustering selectKeyposes(std::vector<Candidate>& candidates, double k, Warnings& warnings)
{
    const int nc = static_cast<int>(candidates.size());
    std::vector<double> intensity(nc);
    for (int c = 0; c < nc; ++c)
        intensity[c] = candidates[c].intensity;
    const WardMojena wm = wardMojena(intensity, k);
    Clustering cl;
    cl.fusionLevels = wm.fusionLevels;
    cl.threshold = wm.threshold;
    cl.count = wm.clusters;
    cl.stopStage = wm.stopStage;
    cl.note = wm.note;
    cl.sizes.assign(wm.clusters, 0);
    cl.means.assign(wm.clusters, 0.0);
    for (int c = 0; c < nc; ++c) {
        candidates[c].cluster = wm.labels[c];
        cl.sizes[wm.labels[c]] += 1;
        cl.means[wm.labels[c]] += intensity[c];
    }
    for (int q = 0; q < wm.clusters; ++q)
        cl.means[q] /= std::max(1, cl.sizes[q]);
    if (nc == 0) {
        warnings.push_back({"no-candidates", "the speed curve has no local minimum", 0});
    } else if (wm.clusters <= 1) {
        for (auto& c : candidates)
            c.keypose = c.intensity > 0;
        warnings.push_back(
            {"one-cluster",
             "only one cluster ("
                 + (wm.note.empty() ? std::string("no fusion level exceeds Mojena's bound")
                                    : wm.note)
                 + "): every candidate with U > 0 is kept",
             0});
    } else {
        const int lowest = static_cast<int>(std::min_element(intensity.begin(), intensity.end())
                                            - intensity.begin());
        cl.deletedCluster = wm.labels[lowest];
        for (auto& c : candidates)
            c.keypose = c.cluster != cl.deletedCluster;
    }
    std::vector<int> order(nc);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return intensity[a] > intensity[b]; });
    for (int r = 0; r < nc; ++r)
        candidates[order[r]].rank = r + 1;
    return cl;
}

}  // namespace keypose
