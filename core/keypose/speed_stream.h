// Steps 2–4 of the method: position low-pass, speed stream, candidates (METHOD.md).
#pragma once

#include "core/model/error.h"

#include <Eigen/Core>
#include <vector>

namespace keypose {

// Steps 2–3: low-pass each column of `rows` at fc in place (skipped, with a warning, at or
// above the Nyquist frequency), then v(n) = ‖pF(n+1) − pF(n)‖ / dt, n = 0 … N−2 (Eq. 3).
Eigen::VectorXd speedStream(Eigen::Ref<Eigen::MatrixXd> rows, double fc, double dt,
                            Warnings& warnings);

// The noise floor of V and of every F[V, f] (docs/method.md, "Noise floor"): values
// within it of zero count as zero, so a motionless stretch is one flat run and makes no minima.
// max(1e-6 × speed unit, 1e-6 × mean(V)); `unit` is the speed of one body height per second
// in V's units (1 when heights are normalised).
double noiseFloor(const Eigen::VectorXd& speed, double unit);

// Step 4: the candidates, sample indices of the local minima of V above the noise floor.
std::vector<int> candidateSamples(const Eigen::VectorXd& speed, double floor);

}  // namespace keypose
