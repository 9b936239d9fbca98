// BVH reader: any channel order per joint, End Sites, CRLF/CR/tabs/BOM, locale-independent numbers.
#pragma once

#include "core/formats/limits.h"
#include "core/model/clip.h"

#include <string>
#include <string_view>

namespace keypose {

// Reads a BVH file from disk, streaming the MOTION section (the file is never held whole in
// memory). Throws ParseError ("file:line:column: error: ...") for anything malformed.
// Repairs (fewer rows than `Frames:` declares, ...) are reported in Clip::warnings.
Clip loadBvh(const std::string& path, const ParseLimits& limits = {});

// Parses BVH text already in memory; `name` is used in error messages.
Clip parseBvh(std::string_view text, const std::string& name, const ParseLimits& limits = {});

}  // namespace keypose
