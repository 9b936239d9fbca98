// `keypose-cli analyze`: clips in, keyposes out as text, JSON and CSV, several clips in parallel.
#pragma once

#include "core/formats/clip_loader.h"
#include "core/keypose/params.h"

#include <string>
#include <vector>

namespace keypose::cli {

struct AnalyzeOptions {
    std::vector<std::string> clips;
    std::string jsonPath;  // "" none, "-" stdout
    std::string csvPath;
    bool full = false;     // JSON adds V and the per-scale minima
    int jobs = 0;          // 0 = one per core
    bool progress = true;  // progress bar when stderr is a terminal
    std::string mappingStore;  // folder of remembered role mappings ("" none)
    LoadOptions load;
    Params params;
};

// Returns the process exit code: 0 when every clip succeeded, 1 otherwise (each failure is
// reported on stderr as "file:line: error: …"; the other clips are still processed).
int runAnalyze(const AnalyzeOptions& options);

}  // namespace keypose::cli
