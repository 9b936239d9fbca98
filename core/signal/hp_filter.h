// Hodrick–Prescott low-pass filter (METHOD.md "HP filter").
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>

namespace keypose {

// λ for a 50 %-gain cut-off fc at sampling interval dt: G(ω) = 1 / (1 + 4λ(1 − cos ω)²) = 1/2 at
// ω = 2π fc dt, so λ = 1 / (4 (1 − cos ω)²), with 1 − cos ω computed as 2 sin²(ω/2).
double hpLambda(double fc, double dt);

// The banded LDLᵀ factor of A = I + λ DᵀD for one λ. The leading rows of the factor do not
// depend on N and converge to a steady state, so one factor serves every series length:
// rows are stored up to convergence, the last two rows are recomputed per N.
class HpFactor {
public:
    explicit HpFactor(double lambda);
    double lambda() const { return m_lambda; }
    // Solves (I + λ DᵀD) τ = y in place, O(N); y.size() >= 3 (shorter series are left as is).
    // The least-squares line is removed first (D·line = 0) and one step of iterative
    // refinement is applied, with λ·D·τ evaluated in long double; max error / range(y) stays
    // below 1e-6 up to λ = 1e10. Safe to call from several threads at once.
    void solve(std::span<double> y) const;
    // Rows of the length-independent leading factor that are stored (the rest equal the
    // steady row); e.g. ~5,000 at λ = 1.3e9, ~10,000 at 1e10.
    int storedRows() const;

    struct Impl;

private:
    friend void hpLowPassColumns(Eigen::Ref<Eigen::MatrixXd>, double, double);
    friend void hpLowPassBank(std::span<const double>, std::span<const double>, double,
                              Eigen::Ref<Eigen::MatrixXd>);
    double m_lambda;
    std::shared_ptr<const Impl> m_impl;
};

// Shared, thread-safe cache of factors keyed by λ (never evicted: one per distinct λ).
std::shared_ptr<const HpFactor> hpFactor(double lambda);

// Trend of y at 50 %-gain frequency fc (Hz) for sample interval dt, in place; N < 3 is left
// unchanged. These functions always filter: skipping the filter when fc is at or above the
// Nyquist frequency (fc·dt >= 0.5, METHOD.md step 2) is the caller's decision (the extractor
// does it and warns). Throws AnalysisError when fc or dt is not positive and finite.
void hpLowPass(std::span<double> y, double fc, double dt);

// Each column of `columns` filtered in place (the 48 joint coordinates share one factor).
void hpLowPassColumns(Eigen::Ref<Eigen::MatrixXd> columns, double fc, double dt);

// Filter bank: out.col(j) = trend of y at fcs[j] (out must be N × fcs.size()). Same result as
// hpLowPass per column (bitwise), but four systems are solved interleaved (~1.2× faster).
void hpLowPassBank(std::span<const double> y, std::span<const double> fcs, double dt,
                   Eigen::Ref<Eigen::MatrixXd> out);

}  // namespace keypose
