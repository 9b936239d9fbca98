#include "core/keypose/speed_stream.h"

#include "core/signal/extrema.h"
#include "core/signal/hp_filter.h"

#include <algorithm>
#include <future>
#include <thread>
#include <sstream>

namespace keypose {

namespace {
// As the bank (scale_levels.cpp): series this long filter on two threads.
constexpr Eigen::Index kParallelRows = 100000;
}  // namespace

Eigen::VectorXd speedStream(Eigen::Ref<Eigen::MatrixXd> rows, double fc, double dt,
                            Warnings& warnings)
{
    if (fc * dt >= 0.5) {
        std::ostringstream s;
        s.precision(3);
        s << "position low-pass skipped: fc = " << fc << " Hz is at or above the Nyquist frequency "
          << 0.5 / dt << " Hz";
        warnings.push_back({"lowpass-skipped", s.str(), 0});
    } else if (rows.rows() >= kParallelRows && rows.cols() >= 16 &&
               std::thread::hardware_concurrency() >= 2) {
        // An hour-long clip: the columns' solves split over two threads, each column solved
        // exactly as alone (hpLowPassColumns is column by column, bit for bit).
        const Eigen::Index left = (rows.cols() / 2 + 7) / 8 * 8;  // whole interleaved groups
        auto right = std::async(std::launch::async, [&] {
            hpLowPassColumns(rows.rightCols(rows.cols() - left), fc, dt);
        });
        hpLowPassColumns(rows.leftCols(left), fc, dt);
        right.get();
    } else {
        hpLowPassColumns(rows, fc, dt);
    }
    const Eigen::Index n = rows.rows();
    Eigen::VectorXd v(std::max<Eigen::Index>(0, n - 1));
    for (Eigen::Index i = 0; i + 1 < n; ++i)
        v[i] = (rows.row(i + 1) - rows.row(i)).norm() / dt;
    return v;
}

double noiseFloor(const Eigen::VectorXd& speed, double unit)
{
    // Roundoff in the V of identical frames is ~1e-14 body heights/s; the lowest V on the
    // shared clips is ~0.03. 1e-6 lies far from both (docs/method.md, "Noise floor").
    constexpr double kFloor = 1e-6;
    const double mean = speed.size() > 0 ? speed.mean() : 0.0;
    return kFloor * std::max(unit, mean);
}

std::vector<int> candidateSamples(const Eigen::VectorXd& speed, double floor)
{
    return localMinima({speed.data(), static_cast<std::size_t>(speed.size())}, floor);
}

}  // namespace keypose
