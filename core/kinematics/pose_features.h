// Step 1 of the method (METHOD.md): what of a pose the speed is measured on — the principal
// joints in the pelvis frame (Eq. 1) — and the body height that normalises it.
#pragma once

#include "core/kinematics/joint_roles.h"
#include "core/model/clip.h"

#include <Eigen/Core>

namespace keypose {

// Principal-joint positions in the pelvis frame, frames [first, last] (N x 48), divided by
// `height` when height > 0.
Eigen::MatrixXd principalJointSeries(const Clip& clip, const RoleMap& roles, int first, int last,
                                     double height);
// Body height from the rest pose (feet to head top), file units.
double restBodyHeight(const Skeleton& skeleton, const RoleMap& roles);

}  // namespace keypose
