// Correspondence of minima between adjacent scales (METHOD.md step 6).
#include "core/keypose/matching.h"

#include <cstdint>
#include <cstdlib>

namespace keypose {

namespace {

// Every element of the shorter sorted list s (K) gets a distinct element of the longer list
// L (M >= K), order preserved, minimising Σ |s_k − L_j(k)|:
//     C[0, j] = |s_0 − L_j|,   C[k, j] = |s_k − L_j| + min_{j' < j} C[k−1, j'],
// with a running prefix minimum. Element k can only take j ∈ [k, k + M − K] (the others need
// room on both sides), so the table is kept as a band of width M − K + 1: same optimum and,
// since every entry left out is infeasible, the same ties as the full table. Ties: the prefix
// argmin and the final argmin take the earliest index.
std::vector<int> embedShort(std::span<const int> s, std::span<const int> L)
{
    const int K = static_cast<int>(s.size());
    const int M = static_cast<int>(L.size());
    const int W = M - K + 1;
    std::vector<std::int64_t> c(W), next(W);
    // The back-pointer of (k, t) is the earliest argmin of row k−1 over offsets ≤ t, i.e. the
    // last offset ≤ t at which row k−1's running minimum strictly dropped. One bit per cell
    // records those drops: an hour-long clip (K ≈ 20,000, W ≈ 7,000) needs 17 MB, where
    // int32 back-pointers took 560 MB.
    std::vector<std::uint64_t> drops((static_cast<std::size_t>(K) * W + 63) / 64, 0);
    auto mark = [&](std::size_t bit) { drops[bit >> 6] |= std::uint64_t{1} << (bit & 63); };
    auto marked = [&](std::size_t bit) { return (drops[bit >> 6] >> (bit & 63)) & 1u; };
    for (int t = 0; t < W; ++t)
        c[t] = std::llabs(static_cast<std::int64_t>(s[0]) - L[t]);
    for (int k = 1; k < K; ++k) {
        std::int64_t pm = c[0];
        const std::size_t row = static_cast<std::size_t>(k - 1) * W;
        mark(row);
        for (int t = 0; t < W; ++t) {
            if (c[t] < pm) {  // strict: keep the earliest index of the running minimum
                pm = c[t];
                mark(row + t);
            }
            next[t] = std::llabs(static_cast<std::int64_t>(s[k]) - L[k + t]) + pm;
        }
        c.swap(next);
    }
    int t = 0;
    for (int q = 1; q < W; ++q)
        if (c[q] < c[t])
            t = q;
    std::vector<int> out(K);
    for (int k = K - 1; k >= 0; --k) {
        out[k] = k + t;
        if (k > 0) {
            const std::size_t row = static_cast<std::size_t>(k - 1) * W;
            while (!marked(row + t))
                --t;  // offset 0 is always marked
        }
    }
    return out;
}

}  // namespace

std::vector<int> matchLevels(std::span<const int> fine, std::span<const int> coarse)
{
    std::vector<int> link(coarse.size(), -1);
    if (fine.empty() || coarse.empty())
        return link;
    if (coarse.size() <= fine.size())
        return embedShort(coarse, fine);
    // More coarse minima than fine ones: every fine minimum gets a distinct coarse one, and
    // the coarse minima left over are dropped from the chain.
    const std::vector<int> sel = embedShort(fine, coarse);
    for (std::size_t k = 0; k < sel.size(); ++k)
        link[sel[k]] = static_cast<int>(k);
    return link;
}

}  // namespace keypose
