#include "core/keypose/scale_levels.h"

#include "core/signal/extrema.h"
#include "core/signal/hp_filter.h"

#include <atomic>
#include <cmath>
#include <future>
#include <sstream>
#include <thread>

namespace keypose {

namespace {

// Series at least this long (~14 min at 120 fps) solve their bank on two threads; shorter ones
// on one — the library index already runs one clip per core, and for a 2,000-frame clip the
// thread's start costs more than half of a ~2 ms bank saves.
constexpr std::size_t kParallelSamples = 100000;

struct Bank {
    std::span<const double> v;
    const std::vector<double>& hz;
    double dt;
    double floor;
    int firstFrame;
    BankLevels& out;

    // F[V, f] at or above Nyquist is V itself (the caller warns once).
    bool filtered(double f) const { return f * dt < 0.5; }

    // Scales [b0, b0 + nb): their 2·nb solves interleaved in `bank`, then minima and u (Eq. 4)
    // into out.levels / out.samples at those indices only (so two threads never share an entry).
    void solveBlock(std::size_t b0, std::size_t nb, Eigen::MatrixXd& bank) const
    {
        std::vector<double> cutoffs;
        std::vector<int> column(2 * nb, -1);  // bank column of F[V, f_i] / F[V, f_i/2], -1 = V
        for (std::size_t q = 0; q < 2 * nb; ++q) {
            const double f = q % 2 == 0 ? hz[b0 + q / 2] : hz[b0 + q / 2] / 2;
            if (filtered(f)) {
                column[q] = static_cast<int>(cutoffs.size());
                cutoffs.push_back(f);
            }
        }
        if (!cutoffs.empty())
            hpLowPassBank(v, cutoffs, dt, bank.leftCols(static_cast<Eigen::Index>(cutoffs.size())));
        for (std::size_t q = 0; q < nb; ++q) {
            const std::size_t i = b0 + q;
            const double* fine = column[2 * q] >= 0 ? bank.col(column[2 * q]).data() : v.data();
            const double* half =
                column[2 * q + 1] >= 0 ? bank.col(column[2 * q + 1]).data() : v.data();
            ScaleLevel& level = out.levels[i];
            std::vector<int>& at = out.samples[i];
            level.hz = hz[i];
            level.edgeZone = static_cast<int>(std::ceil(0.9 / hz[i] / dt));
            at = localMinima({fine, v.size()}, floor);
            level.minima.resize(at.size());
            level.u.resize(at.size());
            for (std::size_t m = 0; m < at.size(); ++m) {
                level.minima[m] = at[m] + firstFrame;
                level.u[m] = std::abs(fine[at[m]] - half[at[m]]);
            }
        }
    }
};

}  // namespace

BankLevels scaleLevels(std::span<const double> v, const std::vector<double>& hz, double dt,
                       double floor, int firstFrame, Warnings& warnings,
                       const std::function<void(double)>& betweenBlocks)
{
    BankLevels out;
    out.levels.resize(hz.size());
    out.samples.resize(hz.size());
    const Bank bank{v, hz, dt, floor, firstFrame, out};
    for (double f : hz)
        if (!bank.filtered(f)) {  // (f/2 is unfiltered only when f is): warn once
            std::ostringstream s;
            s.precision(3);
            s << "scales at or above the Nyquist frequency " << 0.5 / dt
              << " Hz are used unfiltered";
            warnings.push_back({"scale-above-nyquist", s.str(), 0});
            break;
        }
    const bool twoThreads =
        v.size() >= kParallelSamples && std::thread::hardware_concurrency() >= 2 && hz.size() > 1;
    // Solved in blocks of scales: the bank's interleaved solves are faster than one by one, and
    // a block bounds the memory of hour-long clips (16 × N doubles). On two threads each takes
    // blocks of 4 scales (8 solves, still one full interleaved group), so the memory stays the
    // same; each scale's result is computed exactly as on one thread.
    const std::size_t block = twoThreads ? 4 : 8;
    const auto rows = static_cast<Eigen::Index>(v.size());
    // On two threads blocks alternate between this thread (even) and a helper (odd). Only this
    // thread calls `betweenBlocks`; if it throws (a cancel), the helper is stopped and waited for
    // before the exception leaves.
    const std::size_t stride = twoThreads ? 2 * block : block;
    std::atomic<bool> stop{false};
    std::future<void> oddBlocks;
    if (twoThreads)
        oddBlocks = std::async(std::launch::async, [&] {
            Eigen::MatrixXd columns(rows, static_cast<Eigen::Index>(2 * block));
            for (std::size_t b0 = block; b0 < hz.size() && !stop; b0 += stride)
                bank.solveBlock(b0, std::min(block, hz.size() - b0), columns);
        });
    try {
        Eigen::MatrixXd columns(rows, static_cast<Eigen::Index>(2 * block));
        for (std::size_t b0 = 0; b0 < hz.size(); b0 += stride) {
            if (betweenBlocks)
                betweenBlocks(double(b0) / double(hz.size()));
            bank.solveBlock(b0, std::min(block, hz.size() - b0), columns);
        }
    } catch (...) {
        stop = true;
        if (oddBlocks.valid())
            oddBlocks.wait();
        throw;
    }
    if (oddBlocks.valid())
        oddBlocks.get();  // rethrows the helper's exception, if any
    return out;
}

}  // namespace keypose
