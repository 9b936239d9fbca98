#include "core/keypose/lead_trim.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace keypose {
namespace {

// The rule's lengths, in seconds (docs/method.md, "Lead-in / lead-out").
constexpr double kWindowSeconds = 5.0;    // examined at each end (600 frames at 120 fps)
constexpr double kSpikeSeconds = 0.025;   // the spike lies in the first 0.025 s (≥ 3 samples)
constexpr double kMaxTrimSeconds = 0.25;  // at most this much is excluded (30 frames at 120 fps)
constexpr double kSpike = 5.0;            // spike: above 5 × the moving median
constexpr double kSettle = 2.0;           // excluded up to the first sample under 2 × median
constexpr int kMinSamples = 20;           // fewer samples: no statistic, nothing excluded

// Raw per-frame displacement (no filter) of rows [first, first + count): ratios to its own
// median are the same per frame or per second, and for any height scale.
std::vector<double> rawSpeed(const Eigen::MatrixXd& series, int first, int count)
{
    std::vector<double> out(std::max(0, count - 1));
    for (int i = 0; i + 1 < count; ++i)
        out[i] = (series.row(first + i + 1) - series.row(first + i)).norm();
    return out;
}

// numpy's median (mean of the two middle values for an even count).
double median(std::vector<double> v)
{
    const std::size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    double m = v[h];
    if (v.size() % 2 == 0)
        m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + h));
    return m;
}

// `r` is ordered from the clip's end inwards. The median is over the samples that move (above
// 1e-6 of the largest): a clip that is mostly a perfect hold has median 0, and every real
// movement would then look like a spike (a walk's first 30 frames were excluded so).
int trimFromSpike(const std::vector<double>& r, double dt)
{
    if (static_cast<int>(r.size()) < kMinSamples)
        return 0;
    const double peak = *std::max_element(r.begin(), r.end());
    std::vector<double> moving;
    moving.reserve(r.size());
    for (double x : r)
        if (x > 1e-6 * peak)
            moving.push_back(x);
    if (static_cast<int>(moving.size()) < kMinSamples)
        return 0;
    const double m = median(std::move(moving));
    const int inSpikeTime = static_cast<int>(std::ceil(kSpikeSeconds / dt - 1e-9));
    const int spikeSamples = std::min<int>(static_cast<int>(r.size()), std::max(3, inSpikeTime));
    if (!(*std::max_element(r.begin(), r.begin() + spikeSamples) > kSpike * m))
        return 0;
    const int maxTrim = std::max(1, static_cast<int>(std::lround(kMaxTrimSeconds / dt)));
    int k = 0;
    while (k < std::min<int>(static_cast<int>(r.size()), maxTrim) && r[k] > kSettle * m)
        ++k;
    return k;
}

}  // namespace

LeadTrim detectLeadTrim(const Eigen::MatrixXd& series, double dt)
{
    const int frames = static_cast<int>(series.rows());
    const int window = std::max(1, static_cast<int>(std::lround(kWindowSeconds / dt)));
    const int count = std::min(frames, window);
    LeadTrim trim;
    if (count < 2)
        return trim;
    trim.leadIn = trimFromSpike(rawSpeed(series, 0, count), dt);
    std::vector<double> tail = rawSpeed(series, frames - count, count);
    std::reverse(tail.begin(), tail.end());
    trim.leadOut = trimFromSpike(tail, dt);
    return trim;
}

}  // namespace keypose
