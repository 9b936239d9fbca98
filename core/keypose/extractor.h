// The whole method: clip in, Analysis out (METHOD.md pipeline steps 1–10).
#pragma once

#include "core/keypose/analysis.h"
#include "core/model/clip.h"

namespace keypose {

// Throws AnalysisError (bad parameters, missing roles, clip too short).
Analysis analyze(const Clip& clip, const Params& params = {});

// Step 1–3 pieces, exposed for tests and the GUI.
// Principal-joint positions in the pelvis frame, frames [first, last] (N x 48), divided by
// `height` when height > 0.
Eigen::MatrixXd principalJointSeries(const Clip& clip, const RoleMap& roles, int first, int last,
                                     double height);
// Body height from the rest pose (feet to head top), file units.
double restBodyHeight(const Skeleton& skeleton, const RoleMap& roles);
struct LeadTrim { int leadIn = 0; int leadOut = 0; };
// Inserted rest pose at the start (and end) of CMU conversions: frames to exclude, from the
// principal-joint series of the whole clip (any height scale).
LeadTrim detectLeadTrim(const Eigen::MatrixXd& series);

}  // namespace keypose
