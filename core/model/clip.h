// A loaded clip: skeleton + motion + where it came from and what was repaired on the way in.
#pragma once

#include "core/model/error.h"
#include "core/model/motion.h"
#include "core/model/skeleton.h"

#include <map>
#include <string>
#include <vector>

namespace keypose {

enum class ClipFormat { Bvh, AsfAmc, C3d, Gltf, Fbx, Generated };

// Frames first..last (0-based motion rows) of one joint that held no measurement (a C3D marker
// not seen): the motion holds filled values there, for analysis only.
struct MarkerGap {
    int joint = 0;
    int first = 0;
    int last = 0;
};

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
    // Marker clips (C3D, docs/formats.md): gaps filled for analysis, the recognised marker set
    // ("plug-in-gait", empty when generic) and the joints it gives the 16 roles and the pelvis
    // (role name -> joint name), handed to findRoles as overrides below any user mapping.
    std::vector<MarkerGap> gaps;
    std::string markerSet;
    std::map<std::string, std::string> roleHints;
    // What the reader found about the file (label, text) for Clip ▸ Info: FBX's version, takes,
    // declared unit and up axis. Empty for the other formats.
    std::vector<std::pair<std::string, std::string>> facts;

    // File name without the folder, e.g. "07_01.bvh".
    std::string name() const;
};

}  // namespace keypose
