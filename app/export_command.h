// `keypose-cli export CLIP --bvh OUT.bvh [--range FIRST:LAST] [--keyframes [--hold]]`: the clip as
// BVH, trimmed, or as its keyposes alone (core/io/clip_export.h; docs/formats.md, "Export").
#pragma once

#include "core/formats/clip_loader.h"
#include "core/keypose/params.h"

#include <string>

namespace keypose::cli {

struct ExportOptions {
    std::string clip;
    std::string bvhPath;
    std::string range; // "" the whole clip, else "FIRST:LAST" (0-based frames, included)
    bool keyframes = false;
    bool hold = false; // with keyframes: each keypose held until the next
    LoadOptions load;
    Params params;
};

// Prints what it wrote; returns 0, 1 when the clip cannot be read or the file written, 2 for a
// bad range or output (the input itself).
int runExport(const ExportOptions& options);

} // namespace keypose::cli
