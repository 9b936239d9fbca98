// glTF 2.0 reader (.gltf + .bin / data: URIs, and .glb): a skin's joints become the Skeleton,
// one animation becomes the Motion (docs/formats.md, "glTF 2.0").
#pragma once

#include "core/formats/limits.h"
#include "core/model/clip.h"

#include <string>
#include <string_view>
#include <vector>

namespace keypose {

// Reads `path` (.gltf or .glb) and evaluates one animation: `animation` is its name, or
// "#"-less decimal index, or empty for the first. Buffers given by relative URI are read from
// the .gltf's folder. Throws ParseError ("Fox.glb: error: accessor 12: expected …"; GLB
// framing errors name the byte offset, JSON syntax errors the byte of the JSON text).
Clip loadGltf(
    const std::string& path, const std::string& animation = {}, const ParseLimits& limits = {});

// The same on bytes in memory; `name` is used in messages. External buffer URIs are resolved
// against `baseDir`; with an empty `baseDir` they are refused (the fuzz harness).
Clip parseGltf(std::string_view bytes, const std::string& name, const std::string& baseDir,
    const std::string& animation = {}, const ParseLimits& limits = {});

// The animations' names in file order ("" for an unnamed one). Throws ParseError.
std::vector<std::string> gltfAnimationNames(const std::string& path);

// Splits "Fox.glb#Walk" into ("Fox.glb", "Walk") when the part before the last '#' ends in
// .gltf or .glb (any case); else returns (reference, "").
std::pair<std::string, std::string> splitGltfReference(const std::string& reference);

} // namespace keypose
