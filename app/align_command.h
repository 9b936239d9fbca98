// `keypose-cli align A B [C D] [--mirror] [--json FILE|-]`: clips aligned on their keyposes
// (core/keypose/alignment.h; docs/method.md, "Aligning clips").
#pragma once

#include "core/formats/clip_loader.h"
#include "core/keypose/params.h"

#include <string>
#include <vector>

namespace keypose::cli {

struct AlignCommandOptions {
    std::vector<std::string> clips; // two or more; the first is the common time's
    bool mirror = false;
    std::string jsonPath; // "" none, "-" stdout (then no text)
    LoadOptions load;
    Params params;
};

// Prints the matched keyposes (frames and times per clip), the time map and the mean pose
// distance. 0 on success, 1 when a clip cannot be read or has no human joint roles.
int runAlign(const AlignCommandOptions& options);

} // namespace keypose::cli
