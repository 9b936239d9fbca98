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

// Ungated: the number of matches is min(K, M) and the total |Δ| minimal (METHOD.md step 6).
std::vector<int> matchAll(std::span<const int> fine, std::span<const int> coarse)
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

// Gated, on one stretch of both lists: links only where |Δ| <= gap; the most links, then the
// least total |Δ|. A plain alignment table (skip either side free, a link scores BIG − |Δ| with
// BIG above any total cost); ties prefer a link, then skipping the fine minimum.
struct GatedScratch {
    std::vector<std::int64_t> prev, row;
    std::vector<std::uint8_t> step;
};

void matchGated(std::span<const int> fine, std::span<const int> coarse, int gap, int fineAt,
                int coarseAt, std::vector<int>& link, GatedScratch& scratch)
{
    const std::size_t n = fine.size(), m = coarse.size();
    if (n == 1 && m == 1) {  // the common stretch: one minimum each, within the gap
        link[coarseAt] = fineAt;
        return;
    }
    const std::int64_t big =
        static_cast<std::int64_t>(gap) * static_cast<std::int64_t>(std::min(n, m) + 1) + 1;
    std::vector<std::int64_t>& prev = scratch.prev;
    std::vector<std::int64_t>& row = scratch.row;
    std::vector<std::uint8_t>& step = scratch.step;  // 1 link, 2 skip fine, 3 skip coarse
    prev.assign(m + 1, 0);
    row.assign(m + 1, 0);
    step.assign((n + 1) * (m + 1), 0);
    for (std::size_t j = 1; j <= m; ++j)
        step[j] = 3;
    for (std::size_t i = 1; i <= n; ++i) {
        row[0] = 0;
        step[i * (m + 1)] = 2;
        for (std::size_t j = 1; j <= m; ++j) {
            std::int64_t best = prev[j];
            std::uint8_t how = 2;
            if (row[j - 1] > best) {
                best = row[j - 1];
                how = 3;
            }
            const std::int64_t d =
                std::llabs(static_cast<std::int64_t>(fine[i - 1]) - coarse[j - 1]);
            if (d <= gap && prev[j - 1] + big - d >= best) {
                best = prev[j - 1] + big - d;
                how = 1;
            }
            row[j] = best;
            step[i * (m + 1) + j] = how;
        }
        prev.swap(row);
    }
    for (std::size_t i = n, j = m; i > 0 && j > 0;) {
        const std::uint8_t how = step[i * (m + 1) + j];
        if (how == 1)
            link[coarseAt + --j] = fineAt + static_cast<int>(--i);
        else if (how == 2)
            --i;
        else
            --j;
    }
}

}  // namespace

std::vector<int> matchLevels(std::span<const int> fine, std::span<const int> coarse, int maxGap,
                             int* changed)
{
    std::vector<int> link = matchAll(fine, coarse);
    bool within = true;
    for (std::size_t m = 0; m < link.size() && within; ++m)
        within = link[m] < 0
                 || std::llabs(static_cast<long long>(coarse[m]) - fine[link[m]]) <= maxGap;
    if (within)
        return link;  // the bound does not act: the unbounded optimum, ties and all
    // No link may span more than maxGap, so the lists fall apart into stretches separated by
    // gaps wider than maxGap (no link can cross one), each solved alone.
    std::vector<int> gated(coarse.size(), -1);
    GatedScratch scratch;
    constexpr std::size_t kMaxCells = std::size_t{1} << 22;  // 4 M table cells per stretch
    std::size_t i = 0, j = 0;
    while (i < fine.size() || j < coarse.size()) {
        const std::size_t i0 = i, j0 = j;
        long long last = 0;
        bool first = true;
        while (i < fine.size() || j < coarse.size()) {
            const bool takeFine = j >= coarse.size() || (i < fine.size() && fine[i] <= coarse[j]);
            const long long t = takeFine ? fine[i] : coarse[j];
            if (!first && t - last > maxGap)
                break;
            first = false;
            last = t;
            (takeFine ? i : j)++;
        }
        const auto f = fine.subspan(i0, i - i0);
        const auto c = coarse.subspan(j0, j - j0);
        if (f.empty() || c.empty())
            continue;
        if (f.size() * c.size() <= kMaxCells) {
            matchGated(f, c, maxGap, static_cast<int>(i0), static_cast<int>(j0), gated, scratch);
        } else {
            // A pathological stretch (minima denser than maxGap over thousands of them): the
            // unbounded optimum there, its overlong links cut.
            const std::vector<int> part = matchAll(f, c);
            for (std::size_t q = 0; q < part.size(); ++q)
                if (part[q] >= 0 && std::llabs(static_cast<long long>(c[q]) - f[part[q]]) <= maxGap)
                    gated[j0 + q] = static_cast<int>(i0) + part[q];
        }
    }
    if (changed)
        for (std::size_t q = 0; q < link.size(); ++q)
            *changed += gated[q] != link[q];
    return gated;
}

}  // namespace keypose
