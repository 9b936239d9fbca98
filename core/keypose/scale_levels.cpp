#include "core/keypose/scale_levels.h"

#include "core/signal/extrema.h"
#include "core/signal/hp_filter.h"

#include <cmath>
#include <sstream>

namespace keypose {

BankLevels scaleLevels(std::span<const double> v, const std::vector<double>& hz, double dt,
                       double floor, int firstFrame, Warnings& warnings,
                       const std::function<void(double)>& betweenBlocks)
{
    // Solved in blocks of scales: the bank's interleaved solves are faster than one by one,
    // and a block bounds the memory of hour-long clips (16 × N doubles).
    constexpr std::size_t kBlock = 8;
    BankLevels out;
    out.levels.resize(hz.size());
    out.samples.resize(hz.size());
    Eigen::MatrixXd bank(static_cast<Eigen::Index>(v.size()), 2 * kBlock);
    bool warnedNyquist = false;
    for (std::size_t b0 = 0; b0 < hz.size(); b0 += kBlock) {
        if (betweenBlocks)
            betweenBlocks(double(b0) / double(hz.size()));
        const std::size_t nb = std::min(kBlock, hz.size() - b0);
        std::vector<double> cutoffs;
        std::vector<int> column(2 * nb, -1);  // bank column of F[V, f_i] / F[V, f_i/2], -1 = V
        for (std::size_t q = 0; q < 2 * nb; ++q) {
            const double f = q % 2 == 0 ? hz[b0 + q / 2] : hz[b0 + q / 2] / 2;
            if (f * dt < 0.5) {
                column[q] = static_cast<int>(cutoffs.size());
                cutoffs.push_back(f);
            } else if (!warnedNyquist) {
                std::ostringstream s;
                s.precision(3);
                s << "scales at or above the Nyquist frequency " << 0.5 / dt
                  << " Hz are used unfiltered";
                warnings.push_back({"scale-above-nyquist", s.str(), 0});
                warnedNyquist = true;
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
    return out;
}

}  // namespace keypose
