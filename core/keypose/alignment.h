// Clips aligned on their keyposes (issue 19; docs/method.md, "Aligning clips"): each clip's
// keypose sequence is matched to the first clip's by dynamic time warping over the pose
// distance of Find Similar Poses (principal joints relative to the root, body heights, facing
// removed; optionally mirrored), one-to-one and in time order, a keypose without a partner
// costing a constant; between matched keyposes a clip's time maps piecewise linearly onto the
// first clip's (the common time).
#pragma once

#include "core/kinematics/joint_roles.h"
#include "core/kinematics/pose_descriptor.h"
#include "core/model/clip.h"

#include <utility>
#include <vector>

namespace keypose {

// One clip as the alignment sees it: its keyposes (file frames, time order) and their poses.
struct AlignedClip {
    std::vector<int> frames;
    std::vector<Descriptor> poses; // one per frame
    double frameTime = 1.0 / 120.0;
    int frameCount = 0;
    double duration() const { return frameCount > 1 ? (frameCount - 1) * frameTime : 0.0; }
};

// The clip's keyposes `frames` with their descriptors. ParseError naming the clip for a skeleton
// with no human joint roles (a generic skeleton: the pose distance needs the 16 principal joints).
AlignedClip alignedClip(const Clip& clip, const RoleMap& roles, const std::vector<int>& frames);

struct AlignOptions {
    // Each clip after the first may be matched as its mirror (left and right swapped), when that
    // costs less than as it is; without it mirrored poses are different poses.
    bool mirror = false;
    // Cost of a keypose left without a partner, in body heights of pose distance: two keyposes
    // farther apart than twice this are never matched (docs/method.md, "Aligning clips").
    double gapCost = 0.1;
};

// A clip's time (seconds) onto the common time: knots (clip time, common time), both strictly
// increasing; linear between them, slope 1 beyond the first and the last.
struct TimeMap {
    std::vector<std::pair<double, double>> knots;
    double toCommon(double clipTime) const;
    double fromCommon(double commonTime) const;
};

struct Alignment {
    // One row per matched group or unmatched keypose, in common-time order; each row holds a
    // keypose frame per clip (clip order) or -1 where that clip has no partner.
    std::vector<std::vector<int>> rows;
    std::vector<double> rowTimes; // common time of each row, seconds
    std::vector<TimeMap> maps; // per clip; the first clip's is the identity
    std::vector<bool> mirrored; // per clip: matched as its mirror
    // Pose distance of each matched keypose to its partner in the first clip (clip order,
    // then row order), and their mean (0 with no match).
    std::vector<double> distances;
    double meanDistance = 0.0;
    int matched = 0; // keypose pairs with the first clip
};

// Aligns clips[1..] to clips[0]. Two to four clips in the GUI; any number here.
Alignment alignClips(const std::vector<AlignedClip>& clips, const AlignOptions& options = {});

// The matched pairs of two keypose sequences: DTW with gaps over `cost(i, j)` (one-to-one,
// monotone; a gap costs `gapCost`). Exposed for tests; returns (i, j) index pairs in order.
std::vector<std::pair<int, int>> matchSequences(const std::vector<std::vector<double>>& cost,
                                                double gapCost, double* total = nullptr);

}  // namespace keypose
