// Inserted rest pose at the start (and end) of CMU conversions (METHOD.md, "What real clips do").
#pragma once

#include <Eigen/Core>

namespace keypose {

struct LeadTrim { int leadIn = 0; int leadOut = 0; };

// Frames to exclude at either end, from the principal-joint series of the whole clip (any
// height scale) sampled every dt seconds. Every length in the rule is a time, so one clip at
// 30 and at 120 fps loses the same span (docs/method.md, "Lead-in / lead-out").
LeadTrim detectLeadTrim(const Eigen::MatrixXd& series, double dt);

}  // namespace keypose
