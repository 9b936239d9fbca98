// A loaded clip: skeleton + motion + where it came from and what was repaired on the way in.
#pragma once

#include "core/model/error.h"
#include "core/model/motion.h"
#include "core/model/skeleton.h"

#include <string>

namespace keypose {

enum class ClipFormat { Bvh, AsfAmc, Generated };

struct Clip {
    std::string path;          // the motion file (.bvh or .amc), or a name for generated clips
    std::string skeletonPath;  // the .asf for ASF/AMC, else empty
    ClipFormat format = ClipFormat::Bvh;
    Skeleton skeleton;
    Motion motion;
    // Frame k of `motion` is numbered k + firstFrameNumber in the file (AMC counts from 1,
    // BVH rows from 0). Every output uses 0-based motion rows; this is for display only.
    int firstFrameNumber = 0;
    double lengthUnitToMetres = 0.0;  // 0 = unknown; inferred units for display
    Warnings warnings;                // repairs made while loading

    // File name without the folder, e.g. "07_01.bvh".
    std::string name() const;
};

}  // namespace keypose
