// The whole method: clip in, Analysis out (METHOD.md pipeline steps 1–10).
#pragma once

#include "core/keypose/analysis.h"
#include "core/keypose/lead_trim.h"
#include "core/kinematics/pose_features.h"
#include "core/model/clip.h"

#include <atomic>
#include <functional>
#include <stdexcept>

namespace keypose {

// Cooperative cancellation and progress for one analyze() call (the GUI's worker thread, the
// library indexer). Both are optional; progress is called on the analysing thread with the
// fraction done (0–1) and the step's name, and must be cheap.
struct AnalyzeControl {
    const std::atomic<bool>* cancel = nullptr;  // set from any thread; analyze() then throws
    std::function<void(double fraction, const char* step)> progress;
};

// Thrown by analyze() when its AnalyzeControl::cancel was set; carries no result.
class AnalysisCancelled : public std::runtime_error {
public:
    AnalysisCancelled() : std::runtime_error("analysis cancelled") {}
};

// Throws AnalysisError (bad parameters, missing roles, clip too short) or AnalysisCancelled.
Analysis analyze(const Clip& clip, const Params& params = {}, const AnalyzeControl& control = {});

// Step 1 (principalJointSeries, restBodyHeight) lives in core/kinematics/pose_features.h, the
// lead-in/out test in lead_trim.h, steps 2–4 in speed_stream.h, 5 in scale_levels.h, 6–7 in
// chains.h, 8–9 in selection.h.

}  // namespace keypose
