// Step 1 of the method (METHOD.md): what of a pose the speed is measured on — the principal
// joints in the pelvis frame (Eq. 1) — and the body height that normalises it.
#pragma once

#include "core/kinematics/joint_roles.h"
#include "core/model/clip.h"

#include <Eigen/Core>

namespace keypose {

// Feature-joint positions in the pelvis frame, frames [first, last] (N x 3·featureJoints: 48 for
// the 16 principal joints, every joint but the root in generic mode), divided by `height` when
// height > 0.
Eigen::MatrixXd principalJointSeries(const Clip& clip, const RoleMap& roles, int first, int last,
                                     double height);
// Body height from the rest pose (feet to head top along the rest pose's up axis), file units;
// in generic mode the rest pose's extent (restExtent).
double restBodyHeight(const Skeleton& skeleton, const RoleMap& roles);
// Largest side of the rest pose's bounding box, file units (0 for coincident joints).
double restExtent(const Skeleton& skeleton);

}  // namespace keypose
