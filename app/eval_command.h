// `keypose-cli eval`: each clip's keyposes scored against its ground truth (paper §4.4).
#pragma once

#include "core/evaluation/methods.h"
#include "core/evaluation/presets.h"
#include "core/evaluation/reconstruction.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/params.h"

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace keypose::cli {

struct EvalOptions {
    std::vector<std::string> clips;
    std::string truthDir; // "" = "<clip>.truth.json" beside each clip
    std::string libraryDir, dbDir; // --library DIR [--db DIR]: truth stored in its library.db first
    std::string jsonPath; // "" none, "-" stdout (the table then goes to stderr)
    std::string method = "adaptive"; // a name of keyposeMethods() (core/evaluation/methods.h)
    MethodSettings settings; // the method's parameters over its defaults (--set NAME=VALUE)
    // "" none (the method's defaults), "auto" the preset of the clip's truth category, or a
    // category of presets() (core/evaluation/presets.h); --set overrides it.
    std::string preset;
    // --reconstruction: the clip rebuilt from the method's keyposes and from uniform sampling
    // with as many (core/evaluation/reconstruction.h), mean / max / velocity error per clip.
    bool reconstruction = false;
    LoadOptions load;
    Params params;
};

// Prints a table of P / R / F per clip and their mean. Returns 0 when every clip was scored,
// 1 when one failed (no ground truth, unreadable clip: "file:line: error: …" on stderr).
int runEval(const EvalOptions& options);

} // namespace keypose::cli
