#include "core/kinematics/batch_trig.h"

// This unit is compiled with -O3 -ffast-math (core/CMakeLists.txt): glibc's <math.h> declares
// the vector variants of sin and cos (libmvec) only under __FAST_MATH__, and GCC vectorises the
// loop only at -O3. Nothing here reassociates: one multiply, then sin and cos.
#include <math.h>

namespace keypose {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
// Two clones: AVX2 (4 doubles a call) and the x86-64 baseline (SSE, 2); the loader picks one.
__attribute__((target_clones("avx2", "default")))
#endif
void sinCosDegrees(const float* degrees, std::size_t n, double* sines, double* cosines)
{
    // Two loops: the float → double conversion in the same loop as the calls keeps GCC from
    // vectorising it.
    for (std::size_t i = 0; i < n; ++i)
        sines[i] = static_cast<double>(degrees[i]) * kDegToRad;
    for (std::size_t i = 0; i < n; ++i) {
        cosines[i] = cos(sines[i]);
        sines[i] = sin(sines[i]);
    }
}

}  // namespace keypose
