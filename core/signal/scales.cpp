// The filter bank's scales (METHOD.md step 5).
#include "core/signal/scales.h"

#include "core/model/error.h"

#include <cmath>
#include <string>

namespace keypose {

namespace {
constexpr int kMaxScales = 10000;
}

std::vector<double> scaleList(double fmax, double fmin, double rf)
{
    if (!(fmax > 0.0) || !std::isfinite(fmax))
        throw AnalysisError("scales: fmax must be positive, got " + std::to_string(fmax));
    if (!(fmin > 0.0) || !std::isfinite(fmin))
        throw AnalysisError("scales: fmin must be positive, got " + std::to_string(fmin));
    if (fmin > fmax)
        throw AnalysisError("scales: fmin (" + std::to_string(fmin) + ") exceeds fmax ("
                            + std::to_string(fmax) + ")");
    if (!(rf > 0.0 && rf < 1.0))
        throw AnalysisError("scales: rf must lie in (0, 1), got " + std::to_string(rf));
    std::vector<double> fs;
    // Each f_i is computed afresh as fmax·rf^(i−1) (never by repeated multiplication), so the
    // comparison with fmin at the boundary sees the same value as the reference's fmax * rf**i.
    for (int i = 0;; ++i) {
        const double f = fmax * std::pow(rf, static_cast<double>(i));
        if (f < fmin)
            break;
        if (static_cast<int>(fs.size()) >= kMaxScales)
            throw AnalysisError("scales: more than " + std::to_string(kMaxScales)
                                + " scales (rf too close to 1 or fmin too small)");
        fs.push_back(f);
    }
    return fs;
}

}  // namespace keypose
