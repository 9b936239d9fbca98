// Reconstruction error (issue 18; docs/method.md, "Reconstruction error"): the clip rebuilt from
// its keyposes alone, compared joint by joint with the clip itself — the measure
// keyframe-extraction papers report, and a quality a person can see in the clip view.
//
// The rebuilt clip: between two consecutive keyposes a < f < b, every joint's local rotation is
// the slerp (shorter arc) of its rotations at a and b with t = (f − a)/(b − a) — the Motion's
// Euler channels turned into a quaternion per joint in the joint's own channel order — and every
// position channel (the root's translation) is interpolated linearly; forward kinematics then
// gives the joint positions. Frames before the first keypose hold the first keypose, frames after
// the last hold the last (no extrapolation). At a keypose the rebuilt frame is the keypose itself.
#pragma once

#include "core/keypose/analysis.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/model/clip.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <vector>

namespace keypose {

// Which frames are scored and in what units: frames first … last (file frames), errors divided by
// bodyHeight (the analysis's: restBodyHeight, what the engine normalises by), velocities per
// second of frameTime.
struct ReconstructionSpan {
    int first = 0;
    int last = -1;
    double bodyHeight = 1.0;
    double frameTime = 1.0 / 120.0;

    int frames() const { return last >= first ? last - first + 1 : 0; }
};

// The analysis's span: analysis.firstFrame … lastFrame, its body height and 1/fps.
ReconstructionSpan reconstructionSpan(const Analysis& analysis);

// The original clip's world joint positions over a span, computed once per clip (forward
// kinematics of every frame), so that each new keypose set needs forward kinematics only of the
// rebuilt frames. positions[(f − first) · joints + j].
struct ReconstructionBase {
    ReconstructionSpan span;
    int joints = 0;
    std::vector<Eigen::Vector3d> positions;
};
ReconstructionBase reconstructionBase(const Clip& clip, const ReconstructionSpan& span);

// The figures for one keypose set over the span. e(f), the frame's position error, is the mean
// over every joint of the skeleton (End Sites included) of |p̂_j(f) − p_j(f)| / bodyHeight (p̂ the
// rebuilt, p the original world position). ev(f), the frame's velocity error for f > first, is the
// mean over joints of |v̂_j(f) − v_j(f)| / bodyHeight with v_j(f) = (p_j(f) − p_j(f − 1)) /
// frameTime (backward differences, body heights per second).
struct ReconstructionError {
    double mean = 0.0; // mean of e(f) over the span's frames, body heights
    double max = 0.0; // max of e(f), body heights
    double velocity = 0.0; // mean of ev(f) over frames first + 1 … last, body heights / s
    int frames = 0; // frames scored (0: no keypose, nothing rebuilt; figures NaN)
    int keyposes = 0; // keyposes used
};

struct Reconstruction {
    ReconstructionError error;
    std::vector<double> curve; // e(f) for f = first … last (empty without keyposes)
};

// The clip rebuilt from `keyposes` (file frames, any order; duplicates and frames outside the
// clip are ignored) and scored over `span`. `base`, when given, must come from the same clip and
// span: the original positions are read from it instead of being recomputed.
Reconstruction reconstruct(const Clip& clip, const ReconstructionSpan& span,
    const std::vector<int>& keyposes, const ReconstructionBase* base = nullptr);
// Over the analysis's span.
Reconstruction reconstruct(
    const Clip& clip, const Analysis& analysis, const std::vector<int>& keyposes);

// One rebuilt frame (any frame of the clip), for tests and inspection.
Pose rebuiltPose(const Clip& clip, const std::vector<int>& keyposes, int frame);

// One frame's local joint state, what the slerp interpolates: per joint the local rotation as
// computePose applies it (C · R_ch1 R_ch2 R_ch3 · Cᵀ, identity without rotation channels) and the
// translation from the parent (the OFFSET with the position channels put in).
struct LocalPose {
    std::vector<Eigen::Quaterniond> rotations;
    std::vector<Eigen::Vector3d> translations;
};
LocalPose localPose(const Clip& clip, int frame);

// The rebuilt clip's local states for frames first … last (clamped to the clip), in time order
// (core/io/clip_export writes them as BVH): `visit(frame, keypose, local)` with `keypose` the
// keypose frame whose state this is (at a keypose, or held before the first / after the last), or
// −1 for a frame interpolated between two. No keyposes: nothing is visited.
void rebuildLocal(const Clip& clip, const std::vector<int>& keyposes, int first, int last,
    const std::function<void(int frame, int keypose, const LocalPose& local)>& visit);

// Uniform sampling, the baseline with the same number of keyposes: `count` frames of first … last
// with the first and last included, frame i = first + round(i · (last − first) / (count − 1))
// (halves round up). count ≥ the span's length gives every frame; count 1 gives {first}; 0 none.
std::vector<int> uniformKeyposes(int first, int last, int count);

} // namespace keypose
