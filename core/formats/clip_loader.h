// One entry point for every supported format, chosen by file extension through the reader
// registry (reader_registry.h, which defines loadClip).
#pragma once

#include "core/formats/limits.h"
#include "core/model/clip.h"

#include <optional>
#include <string>
#include <vector>

namespace keypose {

struct LoadOptions {
    std::string asfPath;          // for .amc: explicit skeleton (else findAsfFor)
    // The reader's companion files as companionFiles() found them (the caller checked them):
    // used instead of looking again. Empty: the reader looks.
    std::vector<std::string> companions;
    std::optional<double> fps;    // overrides the file's rate (AMC default 120)
    ParseLimits limits;
};

// .bvh, .amc (+ its .asf), .c3d (markers, core/formats/c3d.h), .gltf or .glb ("file.glb#Walk"
// or "#1": one animation; the first by default), .fbx ("walk.fbx#Take 001" or "#0": one take;
// the first with curves by default). Throws ParseError.
Clip loadClip(const std::string& path, const LoadOptions& options = {});

}  // namespace keypose
