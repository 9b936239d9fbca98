// Bounds checked before allocating, so a hostile file gives an error instead of exhausting memory.
#pragma once

#include <cstdint>

namespace keypose {

// The frame times a clip may have (docs/method.md, "Frame time"): 10,000 fps down to one frame
// every 10 s. Readers refuse a file outside it, analyze() a clip or an fps override outside it.
// Above 10 kHz the HP filter's λ at the coarsest scale passes 10¹⁶ and its solves lose all
// accuracy.
inline constexpr double kMinFrameTime = 1e-4;
inline constexpr double kMaxFrameTime = 10.0;

struct ParseLimits {
    int maxDepth = 256;             // JOINT nesting
    int maxJoints = 10000;          // joints incl. End Sites
    int maxChannelsPerJoint = 6;    // BVH CHANNELS n, 0..6
    int maxChannels = 60000;        // whole file
    std::int64_t maxValues = 2'000'000'000;  // frames x channels
};

}  // namespace keypose
