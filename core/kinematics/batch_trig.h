// Sines and cosines of many angles at once, for forward kinematics over a whole clip.
#pragma once

#include <cstddef>

namespace keypose {

// sines[i] = sin(degrees[i]·π/180), cosines[i] = cos(…), for i < n. Vectorised (glibc's libmvec,
// AVX2 where the CPU has it): within 4 ULP of std::sin / std::cos (glibc documents ≤ 4 ULP; 1–2
// measured), several times faster (docs/method.md, "Speed"). The per-frame computePose keeps
// std::sin / std::cos; the analysis uses this through principalJointSeries.
void sinCosDegrees(const float* degrees, std::size_t n, double* sines, double* cosines);

}  // namespace keypose
