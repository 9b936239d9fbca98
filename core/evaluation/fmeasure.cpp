#include "core/evaluation/fmeasure.h"

#include "core/model/error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace keypose {

double truthTolerance(std::vector<int> truth)
{
    std::sort(truth.begin(), truth.end());
    truth.erase(std::unique(truth.begin(), truth.end()), truth.end());
    if (truth.size() < 2)
        throw AnalysisError("the F-measure needs two or more ground-truth keyposes to derive its "
                            "tolerance (or a tolerance given)");
    // Mean of consecutive intervals = (last − first) / (n − 1).
    return 0.25 * double(truth.back() - truth.front()) / double(truth.size() - 1);
}

Score scoreKeyposes(std::vector<int> detected, std::vector<int> truth, const ScoreOptions& options)
{
    std::sort(detected.begin(), detected.end());
    detected.erase(std::unique(detected.begin(), detected.end()), detected.end());
    std::sort(truth.begin(), truth.end());
    truth.erase(std::unique(truth.begin(), truth.end()), truth.end());

    Score s;
    s.detected = int(detected.size());
    s.truth = int(truth.size());
    s.tolerance = options.tolerance ? *options.tolerance : truthTolerance(truth);
    if (!(s.tolerance > 0.0) || !std::isfinite(s.tolerance))
        throw AnalysisError("the F-measure tolerance must be a positive number of frames");
    if (options.span) {
        s.span = *options.span;
    } else if (!truth.empty()) {
        s.span = { truth.front() - s.tolerance, truth.back() + s.tolerance };
    } else {
        throw AnalysisError("the F-measure needs a scored span when there is no ground truth");
    }
    // The default span is open at its widened ends (a detection exactly one tolerance outside
    // cannot be correct); a given span is inclusive, as the truth file states it.
    const bool open = !options.span;
    std::vector<int> in;
    for (int d : detected)
        if (open ? (d > s.span.first && d < s.span.last) : (d >= s.span.first && d <= s.span.last))
            in.push_back(d);
    s.detectedInSpan = int(in.size());

    // On a line an optimal matching never crosses (uncrossing two pairs keeps both within the
    // tolerance and does not raise Σ|d − t|), so a DP over the two sorted lists is exact:
    // best[i][j] = best (count, −cost) using in[i..] and truth[j..].
    const size_t n = in.size(), m = truth.size();
    struct Cell {
        int count = 0;
        std::int64_t cost = 0;
        bool better(const Cell& o) const
        {
            return count != o.count ? count > o.count : cost < o.cost;
        }
    };
    // Keypose counts are tens; a frame list of a whole clip on both sides would need gigabytes.
    if (double(n + 1) * double(m + 1) > 4e7)
        throw AnalysisError("the F-measure matches at most ~6,000 × 6,000 keyposes");
    std::vector<Cell> best((n + 1) * (m + 1));
    auto at = [&](size_t i, size_t j) -> Cell& { return best[i * (m + 1) + j]; };
    auto matchable
        = [&](size_t i, size_t j) { return std::abs(double(in[i] - truth[j])) < s.tolerance; };
    for (size_t i = n; i-- > 0;)
        for (size_t j = m; j-- > 0;) {
            Cell c = at(i + 1, j); // detection i unmatched
            if (at(i, j + 1).better(c)) // truth j unmatched
                c = at(i, j + 1);
            if (matchable(i, j)) {
                Cell take = at(i + 1, j + 1);
                ++take.count;
                take.cost += std::abs(in[i] - truth[j]);
                if (!c.better(take)) // ties: match the earlier one
                    c = take;
            }
            at(i, j) = c;
        }
    for (size_t i = 0, j = 0; i < n && j < m;) { // walk the same choices forward
        const Cell& here = at(i, j);
        if (matchable(i, j)) {
            Cell take = at(i + 1, j + 1);
            ++take.count;
            take.cost += std::abs(in[i] - truth[j]);
            if (take.count == here.count && take.cost == here.cost) {
                s.pairs.emplace_back(in[i], truth[j]);
                ++i, ++j;
                continue;
            }
        }
        if (at(i, j + 1).better(at(i + 1, j)))
            ++j;
        else
            ++i;
    }
    s.correct = int(s.pairs.size());
    s.precision = n ? double(s.correct) / double(n) : 0.0;
    s.recall = m ? double(s.correct) / double(m) : 0.0;
    s.f = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
    return s;
}

} // namespace keypose
