// Ward clustering of 1-D intensities with Mojena's Stopping Rule One (METHOD.md step 8).
#include "core/keypose/ward_mojena.h"

#include "core/model/error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>

namespace keypose {

namespace {

// Ward's Lance–Williams value on squared Euclidean distances between clusters of sizes na, nb
// and means ma, mb: 2·na·nb/(na+nb)·(ma − mb)² (for two singletons, (a − b)²). The
// Lance–Williams recursion d(k, i∪j) = ((nk+ni) d(k,i) + (nk+nj) d(k,j) − nk d(i,j)) / (nk+ni+nj)
// yields exactly this closed form, so it is evaluated directly.
double wardLevel(double na, double ma, double nb, double mb)
{
    const double diff = ma - mb;
    return 2.0 * na * nb / (na + nb) * diff * diff;
}

struct Candidate {
    double alpha;
    int left;   // cluster id = its first position in sorted order
    int right;
    std::uint32_t leftVersion;
    std::uint32_t rightVersion;
};

// Min-heap order: smallest level first, ties to the leftmost pair (deterministic).
struct Later {
    bool operator()(const Candidate& a, const Candidate& b) const
    {
        if (a.alpha != b.alpha)
            return a.alpha > b.alpha;
        return a.left > b.left;
    }
};

int find(std::vector<int>& parent, int a)
{
    while (parent[a] != a) {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    return a;
}

}  // namespace

WardMojena wardMojena(std::span<const double> values, double k)
{
    WardMojena out;
    const int n = static_cast<int>(values.size());
    for (double v : values)
        if (!std::isfinite(v))
            throw AnalysisError("Ward clustering: intensities must be finite");
    out.threshold = std::numeric_limits<double>::quiet_NaN();
    out.labels.assign(n, 0);
    if (n == 0) {
        out.note = "no values to cluster";
        return out;
    }

    // On the line, Ward only ever merges clusters that are adjacent in sorted order (a cluster
    // stays an interval; tests/core/test_ward_mojena.cpp checks this against the O(n³) all-pairs
    // Lance–Williams), so a heap over adjacent pairs is exact: O(n log n) time, O(n) memory.
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return values[a] < values[b]; });
    std::vector<double> size(n, 1.0), sum(n);
    std::vector<int> prev(n), next(n);
    std::vector<std::uint32_t> version(n, 0);
    for (int p = 0; p < n; ++p) {
        sum[p] = values[order[p]];
        prev[p] = p - 1;
        next[p] = p + 1 < n ? p + 1 : -1;
    }
    auto level = [&](int a, int b) {
        return wardLevel(size[a], sum[a] / size[a], size[b], sum[b] / size[b]);
    };
    std::priority_queue<Candidate, std::vector<Candidate>, Later> heap;
    for (int p = 0; p + 1 < n; ++p)
        heap.push({level(p, p + 1), p, p + 1, 0, 0});

    std::vector<std::pair<int, int>> merges;  // (left, right) cluster ids in fusion order
    merges.reserve(n > 0 ? n - 1 : 0);
    out.fusionLevels.reserve(n > 0 ? n - 1 : 0);
    while (!heap.empty()) {
        const Candidate c = heap.top();
        heap.pop();
        if (version[c.left] != c.leftVersion || version[c.right] != c.rightVersion
            || next[c.left] != c.right)
            continue;  // stale: one side has merged since
        out.fusionLevels.push_back(c.alpha);
        merges.emplace_back(c.left, c.right);
        const int a = c.left;
        const int b = c.right;
        size[a] += size[b];
        sum[a] += sum[b];
        ++version[a];
        ++version[b];
        next[a] = next[b];
        if (next[b] >= 0)
            prev[next[b]] = a;
        next[b] = -1;
        if (prev[a] >= 0)
            heap.push({level(prev[a], a), prev[a], a, version[prev[a]], version[a]});
        if (next[a] >= 0)
            heap.push({level(a, next[a]), a, next[a], version[a], version[next[a]]});
    }

    const int m = n - 1;
    int stop = m;  // fusions performed; n − stop clusters
    if (n < 3) {
        out.note = "fewer than 3 values: Mojena's rule is undefined; one cluster";
    } else {
        double mean = 0.0;
        for (double a : out.fusionLevels)
            mean += a;
        mean /= m;
        double ss = 0.0;
        for (double a : out.fusionLevels)
            ss += (a - mean) * (a - mean);
        const double sd = std::sqrt(ss / (m - 1));  // sample standard deviation (ddof = 1)
        out.threshold = mean + k * sd;
        for (int j = 0; j < m; ++j) {
            if (out.fusionLevels[j] > out.threshold) {
                stop = j;
                break;
            }
        }
        if (stop == m) {
            std::ostringstream note;
            note << "no fusion level exceeds Mojena's threshold mean + " << k
                 << "·sd = " << out.threshold << ": one cluster";
            // The largest z-score m levels can reach is (m − 1)/√m (one outlier).
            if ((m - 1) / std::sqrt(static_cast<double>(m)) <= k)
                note << " (with " << n << " values no level can exceed it for k = " << k << ")";
            out.note = note.str();
        }
    }
    out.stopStage = stop;
    out.clusters = n - stop;

    // Replay the first `stop` fusions; number clusters by first appearance in input order.
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    for (int j = 0; j < stop; ++j)
        parent[find(parent, merges[j].second)] = find(parent, merges[j].first);
    std::vector<int> labelOfRoot(n, -1);
    std::vector<int> rootOfInput(n);
    for (int p = 0; p < n; ++p)
        rootOfInput[order[p]] = find(parent, p);
    int nextLabel = 0;
    for (int i = 0; i < n; ++i) {
        int& l = labelOfRoot[rootOfInput[i]];
        if (l < 0)
            l = nextLabel++;
        out.labels[i] = l;
    }
    return out;
}

}  // namespace keypose
