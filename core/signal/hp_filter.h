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
    void solve(std::span<double> y) const;

private:
    struct Impl;
    double m_lambda;
    std::shared_ptr<const Impl> m_impl;
};

// Shared, thread-safe cache of factors keyed by λ.
std::shared_ptr<const HpFactor> hpFactor(double lambda);

// Trend of y at 50 %-gain frequency fc (Hz) for sample interval dt, in place.
void hpLowPass(std::span<double> y, double fc, double dt);

// Each column of `columns` filtered in place (the 48 joint coordinates share one factor).
void hpLowPassColumns(Eigen::Ref<Eigen::MatrixXd> columns, double fc, double dt);

}  // namespace keypose
