#include "core/kinematics/block_kinematics.h"

#include <Eigen/Core>

namespace keypose {

namespace {

// Entries of a rotation as 9 frame arrays.
struct Rot {
    double* e[9];
};

Rot rotOf(BlockPoses& out, int joint)
{
    Rot r;
    for (int k = 0; k < 9; ++k)
        r.e[k] = out.rotations.data() + (static_cast<std::size_t>(joint) * 9 + k) * out.capacity;
    return r;
}

}  // namespace

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
// AVX2 (4 doubles a step) where the CPU has it; no FMA, so each entry is the same expression as
// computePose's, rounded the same way.
__attribute__((target_clones("avx2", "default")))
#endif
void computeBlockPoses(const Skeleton& skeleton, const float* values, const double* cosines,
                       const double* sines, int frames, int capacity, BlockPoses& out)
{
    const int n = skeleton.jointCount();
    const std::size_t cap = static_cast<std::size_t>(capacity);
    out.capacity = capacity;
    out.rotations.resize(static_cast<std::size_t>(n) * 9 * cap);
    out.positions.resize(static_cast<std::size_t>(n) * 3 * cap);
    const int m = frames;
    std::vector<double> t(3 * cap), tmp(9 * cap);
    for (int j = 0; j < n; ++j) {
        const int p = skeleton.parents[j];
        const bool axisFrame = j < static_cast<int>(skeleton.axes.size()) &&
                               skeleton.axes[j] != Eigen::Matrix3d::Identity();
        Rot r = rotOf(out, j);
        // R starts as the parent's (BVH, composed column-wise on it) or the identity (the root;
        // ASF: the local rotation M first, then C·M·Cᵀ and the parent's).
        if (p < 0 || axisFrame) {
            for (int k = 0; k < 9; ++k) {
                const double v = (k % 4 == 0) ? 1.0 : 0.0;
                for (int i = 0; i < m; ++i)
                    r.e[k][i] = v;
            }
        } else {
            const Rot rp = rotOf(out, p);
            for (int k = 0; k < 9; ++k)
                for (int i = 0; i < m; ++i)
                    r.e[k][i] = rp.e[k][i];
        }
        for (int a = 0; a < 3; ++a) {
            const double o = skeleton.offsets[j][a];
            for (int i = 0; i < m; ++i)
                t[a * cap + i] = o;
        }
        bool rotated = false;
        const auto& chans = skeleton.channels[j];
        for (std::size_t k = 0; k < chans.size(); ++k) {
            const std::size_t at = (static_cast<std::size_t>(skeleton.firstChannel[j]) + k) * cap;
            const int axis = axisOf(chans[k]);
            if (!isRotation(chans[k])) {
                // Position channels replace the OFFSET component (computePose).
                for (int i = 0; i < m; ++i)
                    t[axis * cap + i] = values[at + i];
                continue;
            }
            rotated = true;
            // R ← R · R_axis: columns (p, q) ← (c·cp + (σs)·cq, (−σs)·cp + c·cq), as rotateColumns.
            const int pc = axis == 0 ? 1 : 0;
            const int qc = axis == 2 ? 1 : 2;
            const double sign = axis == 1 ? -1.0 : 1.0;
            const double* c = cosines + at;
            const double* s = sines + at;
            for (int row = 0; row < 3; ++row) {
                double* cp = r.e[3 * row + pc];
                double* cq = r.e[3 * row + qc];
                for (int i = 0; i < m; ++i) {
                    const double x = cp[i], y = cq[i];
                    cp[i] = c[i] * x + sign * s[i] * y;
                    cq[i] = -sign * s[i] * x + c[i] * y;
                }
            }
        }
        if (axisFrame) {
            const Eigen::Matrix3d& C = skeleton.axes[j];
            auto product = [&](auto left, auto right, double* const* dst) {
                // dst = left · right entry by entry, left/right give entry (row, col) at frame i.
                for (int row = 0; row < 3; ++row)
                    for (int col = 0; col < 3; ++col)
                        for (int i = 0; i < m; ++i)
                            tmp[(3 * row + col) * cap + i] = left(row, 0, i) * right(0, col, i) +
                                                              left(row, 1, i) * right(1, col, i) +
                                                              left(row, 2, i) * right(2, col, i);
                for (int k = 0; k < 9; ++k)
                    for (int i = 0; i < m; ++i)
                        dst[k][i] = tmp[k * cap + i];
            };
            auto local = [&](int row, int col, int i) { return r.e[3 * row + col][i]; };
            if (rotated) {
                // C · M · Cᵀ
                product([&](int row, int col, int) { return C(row, col); }, local, r.e);
                product(local, [&](int row, int col, int) { return C(col, row); }, r.e);
            }
            if (p >= 0) {
                const Rot rp = rotOf(out, p);
                product([&](int row, int col, int i) { return rp.e[3 * row + col][i]; }, local,
                        r.e);
            }
        }
        for (int a = 0; a < 3; ++a) {
            double* pos = out.positions.data() + (static_cast<std::size_t>(j) * 3 + a) * cap;
            if (p < 0) {
                for (int i = 0; i < m; ++i)
                    pos[i] = t[a * cap + i];
                continue;
            }
            const Rot rp = rotOf(out, p);
            const double* pp = out.positions.data() + (static_cast<std::size_t>(p) * 3 + a) * cap;
            const double* r0 = rp.e[3 * a];
            const double* r1 = rp.e[3 * a + 1];
            const double* r2 = rp.e[3 * a + 2];
            for (int i = 0; i < m; ++i)
                pos[i] = pp[i] + (r0[i] * t[i] + r1[i] * t[cap + i] + r2[i] * t[2 * cap + i]);
        }
    }
}

}  // namespace keypose
