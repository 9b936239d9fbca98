// Forward kinematics of many frames at once, laid out so that every step is a loop over frames
// (structure of arrays: the compiler vectorises it). The analysis' step 1 runs on it; the views
// keep the per-frame computePose. Same conventions as computePose (forward_kinematics.h).
#pragma once

#include "core/model/skeleton.h"

#include <cstddef>
#include <vector>

namespace keypose {

// Poses of up to `capacity` frames: entry e of joint j's rotation (e = 3·row + column) at frame i
// is rotations[(9j + e)·capacity + i], coordinate r of its position positions[(3j + r)·capacity + i].
struct BlockPoses {
    int capacity = 0;
    std::vector<double> rotations;
    std::vector<double> positions;
    const double* rotation(int joint, int entry) const
    {
        return rotations.data() + (static_cast<std::size_t>(joint) * 9 + entry) * capacity;
    }
    const double* position(int joint, int axis) const
    {
        return positions.data() + (static_cast<std::size_t>(joint) * 3 + axis) * capacity;
    }
};

// FK of `frames` frames (≤ capacity). Channel c of the skeleton at frame i: values[c·capacity + i]
// (degrees for rotations), and for rotation channels cosines / sines of it at the same place.
void computeBlockPoses(const Skeleton& skeleton, const float* values, const double* cosines,
                       const double* sines, int frames, int capacity, BlockPoses& out);

}  // namespace keypose
