// Bounds checked before allocating, so a hostile file gives an error instead of exhausting memory.
#pragma once

#include <cstdint>

namespace keypose {

struct ParseLimits {
    int maxDepth = 256;             // JOINT nesting
    int maxJoints = 10000;          // joints incl. End Sites
    int maxChannelsPerJoint = 6;    // BVH CHANNELS n, 0..6
    int maxChannels = 60000;        // whole file
    std::int64_t maxValues = 2'000'000'000;  // frames x channels
};

}  // namespace keypose
