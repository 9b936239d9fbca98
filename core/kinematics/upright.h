// Standing a clip upright: the rest pose's up axis turned to +Y (the axis every view, thumbnail
// and plot assumes), exactly — a signed axis permutation applied to offsets and position
// channels, and conjugating every local rotation (which keeps each channel a single-axis rotation).
#pragma once

#include "core/kinematics/skeleton_structure.h"
#include "core/model/clip.h"

#include <Eigen/Core>

namespace keypose {

// The proper rotation (a signed permutation, det +1) taking `up` to +Y; identity for +Y.
Eigen::Matrix3d uprightRotation(const UpAxis& up);

// The clip with every world position p turned into P·p, P = uprightRotation(up). Joint names,
// frames and channel order are kept; a channel's axis and sign may change (Zrotation → Yrotation).
Clip uprightClip(const Clip& clip, const UpAxis& up);

// The clip as every picture draws it: turned upright when its rest pose's up axis (as findRoles
// detects it) is not +Y, else returned unchanged. For callers without an Analysis at hand
// (thumbnail workers, the command line's library thumbnails).
Clip uprightForDrawing(Clip clip);
// The same with the up axis already known (an Analysis's roles.up).
Clip uprightForDrawing(Clip clip, const UpAxis& up);

}  // namespace keypose
