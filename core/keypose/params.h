// The method's parameters, with the paper's values as defaults (paper §3.2, METHOD.md).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace keypose {

struct Params {
    double fc = 10.0;    // position low-pass cut-off, Hz (Eq. 2)
    double fmax = 8.0;   // finest scale, Hz
    double fmin = 0.2;   // coarsest scale, Hz
    double rf = 0.95;    // ratio of adjacent scales
    double k = 2.75;     // Mojena's constant
    // Lead-in/out of an inserted rest pose (CMU conversions): -1 = detect, 0 = keep, n = drop n.
    int leadIn = -1;
    int leadOut = -1;
    bool heightNormalise = true;                  // speeds in body heights per second
    double fps = 0.0;                             // 0 = the clip's own rate
    std::map<std::string, std::string> roleMap;   // role name -> joint name overrides

    // Sets one parameter from "NAME=VALUE" text (CLI --param, settings dialog).
    // Names: fc fmax fmin rf k leadin leadout height_norm fps map.ROLE. Throws AnalysisError.
    void set(const std::string& name, const std::string& value);
    // Checks ranges; throws AnalysisError naming the bad parameter.
    void validate() const;
    // Name/value pairs of every numeric parameter (for output and settings UIs).
    std::vector<std::pair<std::string, std::string>> list() const;
};

}  // namespace keypose
