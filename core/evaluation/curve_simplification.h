// A comparison method of the paper (§4.2, Table 3): Lim & Thalmann's curve simplification.
// The pose curve is simplified recursively until every frame lies within d_e of the polyline
// through the key frames; the key frames are the keyposes (docs/method.md).
#pragma once

#include "core/keypose/analysis.h"
#include "core/model/clip.h"

#include <Eigen/Core>
#include <vector>

namespace keypose {

struct CurveSimplificationParams {
    // Error margin d_e, in the units of the pose curve: the 48-D principal-joint series in the
    // pelvis frame divided by body height (docs/method.md: Table 4's unit is not stated).
    double de = 0.5;
};

// Rows of `curve` (frames × dimensions) kept as keys: the first and last row, then recursively
// the row farthest from the chord between two keys (pose interpolated linearly in time) while
// that distance exceeds `de`. Ascending. Ties go to the earlier row.
std::vector<int> simplifyCurve(const Eigen::MatrixXd& curve, double de);

// Keyposes of the clip by curve simplification, file frames, over the frames the analysis used
// (its roles, lead-in and body height).
std::vector<int> curveSimplificationKeyposes(
    const Clip& clip, const Analysis& analysis, const CurveSimplificationParams& params = {});

} // namespace keypose
