// CMU Acclaim ASF (skeleton) / AMC (motion) reader.
#pragma once

#include "core/formats/limits.h"
#include "core/model/clip.h"

#include <string>
#include <string_view>
#include <vector>

namespace keypose {

// The ASF skeleton as a Skeleton: the root, then one joint per bone placed at the bone's start
// (its parent's tip), named after the bone, plus "<bone>_End" tips for leaf bones. Channels
// follow each bone's `dof` list (root: its `order`), values in the AMC's units; the bone's
// `axis` becomes Skeleton::axes so that local rotation = C·M·Cᵀ.
// How one AMC line maps to Motion columns: the bone's `dof` list (root: `order`) in file order.
struct AsfDofMap {
    std::string bone;           // as named in the AMC ("root" for the root)
    int joint = -1;             // joint index in AsfSkeleton::skeleton
    std::vector<int> columns;   // per dof: Motion column, or -1 for an ignored dof (tx/ty/tz/l)
    std::vector<bool> rotation; // per dof: an angle (converted to degrees when :units angle rad)
};

struct AsfSkeleton {
    Skeleton skeleton;
    std::vector<AsfDofMap> dofs;  // root first, then every bone with dofs
    bool degrees = true;        // :units angle
    double lengthScale = 1.0;   // :units length (CMU: 0.45)
    double massScale = 1.0;
    Warnings warnings;
};

AsfSkeleton parseAsf(std::string_view text, const std::string& name, const ParseLimits& limits = {});
AsfSkeleton loadAsf(const std::string& path, const ParseLimits& limits = {});

// Reads the AMC against its skeleton. Bones missing from a frame keep zeros and are reported
// once in the warnings. fps: AMC carries no frame rate; CMU's is 120.
Clip parseAmc(std::string_view text, const std::string& name, const AsfSkeleton& asf,
              double fps = 120.0, const ParseLimits& limits = {});
Clip loadAsfAmc(const std::string& asfPath, const std::string& amcPath, double fps = 120.0,
                const ParseLimits& limits = {});

// The skeleton file for an .amc: `<subject>.asf` beside it (07_02.amc -> 07.asf), else the only
// .asf in its folder. Throws ParseError naming the .amc when there is none or several.
std::string findAsfFor(const std::string& amcPath);

}  // namespace keypose
