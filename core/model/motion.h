// A motion is a matrix of channel values: one row per frame, one column per channel.
#pragma once

#include <Eigen/Core>

namespace keypose {

// Channel values as in the file (rotations in degrees, positions in file units).
// Stored as float: files carry at most ~7 significant digits, and float halves the memory of
// hour-long clips (432,000 frames x 132 channels = 228 MB instead of 456 MB).
using ChannelMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Motion {
    double frameTime = 1.0 / 120.0;  // seconds per frame, finite and > 0
    ChannelMatrix values;            // frames x channels

    int frameCount() const { return static_cast<int>(values.rows()); }
    double fps() const { return 1.0 / frameTime; }
    double duration() const { return frameCount() * frameTime; }
};

}  // namespace keypose
