// FBX reader (binary 7100–7700, ASCII 6100 and 7x00): the bone hierarchy becomes the Skeleton,
// one animation stack (take) becomes the Motion (docs/formats.md, "FBX").
#pragma once

#include "core/formats/limits.h"
#include "core/model/clip.h"

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace keypose {

// One animation stack (FBX 7) or take (FBX 6) of a file.
struct FbxTake {
    std::string name;
    bool animated = false; // has a curve on a node of the skeleton
    int frames = 0;        // at the file's frame rate
};

// Reads `path` and evaluates one take: `take` is its name, or a decimal index, or empty for the
// first take with curves (Mixamo's empty "Take 001" beside "mixamo.com" is skipped). Throws
// ParseError: binary errors name the byte offset ("walk.fbx: error: byte 1234: …"), ASCII ones
// the line.
Clip loadFbx(const std::string& path, const std::string& take = {}, const ParseLimits& limits = {});

// The same on bytes in memory; `name` is used in messages.
Clip parseFbx(std::string_view bytes, const std::string& name, const std::string& take = {},
    const ParseLimits& limits = {});

// The takes in file order. Throws ParseError.
std::vector<FbxTake> fbxTakes(const std::string& path);

// Every model's world transform (the FBX transform stack, docs/formats.md) at `seconds` of
// `take` (a name, or empty for the rest pose: the models' own properties). For tests and tools:
// the Clip holds rotations relative to the rest pose, this the file's own.
struct FbxNodeWorld {
    std::string name;
    std::string type;           // LimbNode, Null, Mesh, …
    Eigen::Matrix3d rotation;   // world rotation (scale removed)
    Eigen::Vector3d position;   // world position of the node's origin, file units
    Eigen::Vector3d scale;      // world scale per axis
};
std::vector<FbxNodeWorld> fbxWorldTransforms(std::string_view bytes, const std::string& name,
    double seconds, const std::string& take = {});

// Splits "walk.fbx#Take 001" into ("walk.fbx", "Take 001") when the part before the last '#'
// ends in .fbx (any case); else returns (reference, "").
std::pair<std::string, std::string> splitFbxReference(const std::string& reference);

} // namespace keypose
