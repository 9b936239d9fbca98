#include "core/evaluation/reconstruction.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace keypose {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

const float* rowOf(const Clip& clip, int frame)
{
    return clip.motion.values.data() + static_cast<Eigen::Index>(frame) * clip.motion.values.cols();
}

bool hasAxisFrame(const Skeleton& s, int j)
{
    return j < static_cast<int>(s.axes.size()) && s.axes[j] != Eigen::Matrix3d::Identity();
}

// What a keypose contributes to the rebuilt frames: each joint's local rotation (the rotation
// computePose applies: C · R_ch1 R_ch2 R_ch3 · Cᵀ, identity without rotation channels), its
// translation from the parent (the OFFSET with position channels put in, as computePose does) and
// the keypose's own world pose (the rebuilt frame at the keypose and the frames held).
struct KeyState {
    int frame = 0;
    LocalPose local;
    Pose pose;
};

} // namespace

LocalPose localPose(const Clip& clip, int frame)
{
    const Skeleton& s = clip.skeleton;
    const int n = s.jointCount();
    const float* row = rowOf(clip, frame);
    LocalPose k;
    k.rotations.resize(n);
    k.translations.resize(n);
    for (int j = 0; j < n; ++j) {
        Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
        Eigen::Vector3d t = s.offsets[j];
        const float* v = row + s.firstChannel[j];
        bool rotated = false;
        for (std::size_t c = 0; c < s.channels[j].size(); ++c) {
            const Channel ch = s.channels[j][c];
            if (isRotation(ch)) {
                // Intrinsic, in file order: q ← q · R_axis(v), as computePose's column updates.
                q = q
                    * Eigen::Quaterniond(Eigen::AngleAxisd(
                        double(v[c]) * kDegToRad, Eigen::Vector3d::Unit(axisOf(ch))));
                rotated = true;
            } else {
                t[axisOf(ch)] = v[c];
            }
        }
        if (rotated && hasAxisFrame(s, j)) {
            const Eigen::Quaterniond axis(s.axes[j]);
            q = axis * q * axis.conjugate();
        }
        k.rotations[j] = q.normalized();
        k.translations[j] = t;
    }
    return k;
}

namespace {

KeyState keyState(const Clip& clip, int frame)
{
    KeyState k;
    k.frame = frame;
    k.local = localPose(clip, frame);
    computePose(clip.skeleton, rowOf(clip, frame), k.pose);
    return k;
}

// Slerp between two keyposes, prepared once per span: per joint the end rotation on the shorter
// arc (qb negated when qa · qb < 0), the angle θ and 1/sin θ (0 when the rotations are within
// 1e-6 of each other: then the interpolation is linear and renormalised).
struct Segment {
    std::vector<Eigen::Quaterniond> qb;
    std::vector<double> theta, invSin;
};

void prepareSegment(const KeyState& a, const KeyState& b, Segment& seg)
{
    const std::size_t n = a.local.rotations.size();
    seg.qb.resize(n);
    seg.theta.resize(n);
    seg.invSin.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
        double d = a.local.rotations[j].dot(b.local.rotations[j]);
        seg.qb[j] = b.local.rotations[j];
        if (d < 0) {
            d = -d;
            seg.qb[j].coeffs() = -seg.qb[j].coeffs();
        }
        if (d > 1.0 - 1e-6) {
            seg.theta[j] = 0.0;
            seg.invSin[j] = 0.0;
        } else {
            seg.theta[j] = std::acos(d);
            seg.invSin[j] = 1.0 / std::sin(seg.theta[j]);
        }
    }
}

// The local state of the frame a fraction t of the way from keypose a to keypose b: the one slerp.
void interpolateLocal(
    const KeyState& a, const KeyState& b, const Segment& seg, double t, LocalPose& out)
{
    const std::size_t n = a.local.rotations.size();
    out.rotations.resize(n);
    out.translations.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
        Eigen::Quaterniond& q = out.rotations[j];
        if (seg.invSin[j] == 0.0) {
            q.coeffs() = (1.0 - t) * a.local.rotations[j].coeffs() + t * seg.qb[j].coeffs();
            q.normalize();
        } else {
            const double w0 = std::sin((1.0 - t) * seg.theta[j]) * seg.invSin[j];
            const double w1 = std::sin(t * seg.theta[j]) * seg.invSin[j];
            q.coeffs() = w0 * a.local.rotations[j].coeffs() + w1 * seg.qb[j].coeffs();
        }
        out.translations[j] = (1.0 - t) * a.local.translations[j] + t * b.local.translations[j];
    }
}

// World positions of the frame a fraction t of the way from keypose a to keypose b.
void interpolate(const Skeleton& s, const KeyState& a, const KeyState& b, const Segment& seg,
    double t, LocalPose& local, std::vector<Eigen::Matrix3d>& rot, std::vector<Eigen::Vector3d>& pos)
{
    interpolateLocal(a, b, seg, t, local);
    const int n = s.jointCount();
    for (int j = 0; j < n; ++j) {
        const Eigen::Matrix3d r = local.rotations[j].toRotationMatrix();
        const Eigen::Vector3d& tr = local.translations[j];
        const int p = s.parents[j];
        if (p < 0) {
            rot[j] = r;
            pos[j] = tr;
        } else {
            rot[j] = rot[p] * r;
            pos[j] = pos[p] + rot[p] * tr;
        }
    }
}

std::vector<int> cleanKeyposes(const Clip& clip, std::vector<int> keyposes)
{
    const int frames = clip.motion.frameCount();
    std::erase_if(keyposes, [&](int f) { return f < 0 || f >= frames; });
    std::sort(keyposes.begin(), keyposes.end());
    keyposes.erase(std::unique(keyposes.begin(), keyposes.end()), keyposes.end());
    return keyposes;
}

// Walks frames first … last of the rebuilt clip in time order. A frame at a keypose, or held before
// the first / after the last, is handed to `atKey(frame, state)`; a frame between two keyposes to
// `between(frame, a, b, segment, t)`, the segment prepared once per pair.
template <class AtKey, class Between>
void walk(const Clip& clip, const std::vector<int>& keys, int first, int last, AtKey&& atKey,
    Between&& between)
{
    std::vector<KeyState> states;
    states.reserve(keys.size());
    for (int k : keys)
        states.push_back(keyState(clip, k));
    Segment seg;
    std::size_t next = std::lower_bound(keys.begin(), keys.end(), first) - keys.begin();
    std::size_t prepared = 0; // segment (next − 1, next) prepared when prepared == next
    for (int f = first; f <= last; ++f) {
        while (next < keys.size() && keys[next] < f)
            ++next;
        if (next < keys.size() && keys[next] == f) {
            atKey(f, states[next]);
        } else if (next == 0) {
            atKey(f, states.front()); // before the first keypose: held
        } else if (next == keys.size()) {
            atKey(f, states.back()); // after the last: held
        } else {
            const KeyState& a = states[next - 1];
            const KeyState& b = states[next];
            if (prepared != next) {
                prepareSegment(a, b, seg);
                prepared = next;
            }
            between(f, a, b, seg, double(f - a.frame) / double(b.frame - a.frame));
        }
    }
}

// The rebuilt clip's world positions, `visit(frame, positions)` per frame.
template <class Visit>
void rebuild(const Clip& clip, const std::vector<int>& keys, int first, int last, Visit&& visit)
{
    const int n = clip.skeleton.jointCount();
    std::vector<Eigen::Matrix3d> rot(n);
    std::vector<Eigen::Vector3d> pos(n);
    LocalPose local;
    walk(
        clip, keys, first, last,
        [&](int f, const KeyState& k) { visit(f, k.pose.positions); },
        [&](int f, const KeyState& a, const KeyState& b, const Segment& seg, double t) {
            interpolate(clip.skeleton, a, b, seg, t, local, rot, pos);
            visit(f, pos);
        });
}

} // namespace

ReconstructionSpan reconstructionSpan(const Analysis& analysis)
{
    return { analysis.firstFrame, analysis.lastFrame, analysis.bodyHeight, 1.0 / analysis.fps };
}

ReconstructionBase reconstructionBase(const Clip& clip, const ReconstructionSpan& span)
{
    ReconstructionBase base;
    base.span = span;
    base.joints = clip.skeleton.jointCount();
    base.positions.resize(std::size_t(span.frames()) * base.joints);
    Pose pose;
    for (int f = span.first; f <= span.last; ++f) {
        computePose(clip.skeleton, rowOf(clip, f), pose);
        std::copy(pose.positions.begin(), pose.positions.end(),
            base.positions.begin() + std::ptrdiff_t(f - span.first) * base.joints);
    }
    return base;
}

Reconstruction reconstruct(const Clip& clip, const ReconstructionSpan& span,
    const std::vector<int>& keyposesIn, const ReconstructionBase* base)
{
    const std::vector<int> keys = cleanKeyposes(clip, keyposesIn);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Reconstruction out;
    out.error.keyposes = static_cast<int>(keys.size());
    const int frames = std::min(span.last, clip.motion.frameCount() - 1) - span.first + 1;
    if (keys.empty() || frames <= 0 || span.first < 0) {
        out.error.mean = out.error.max = out.error.velocity = nan;
        return out;
    }
    const int n = clip.skeleton.jointCount();
    const double perJoint = 1.0 / (n * span.bodyHeight);
    out.curve.reserve(frames);
    Pose original;
    std::vector<Eigen::Vector3d> diff(n), previous(n); // p̂ − p this frame and the one before
    double sum = 0.0, maxError = 0.0, velocitySum = 0.0;
    rebuild(clip, keys, span.first, span.first + frames - 1,
        [&](int f, const std::vector<Eigen::Vector3d>& rebuilt) {
            const Eigen::Vector3d* p;
            if (base) {
                p = base->positions.data() + std::ptrdiff_t(f - base->span.first) * n;
            } else {
                computePose(clip.skeleton, rowOf(clip, f), original);
                p = original.positions.data();
            }
            double e = 0.0, ev = 0.0;
            for (int j = 0; j < n; ++j) {
                diff[j] = rebuilt[j] - p[j];
                e += diff[j].norm();
                // v̂ − v = ((p̂ − p)(f) − (p̂ − p)(f − 1)) / frameTime
                if (f > span.first)
                    ev += (diff[j] - previous[j]).norm();
            }
            e *= perJoint;
            out.curve.push_back(e);
            sum += e;
            maxError = std::max(maxError, e);
            velocitySum += ev * perJoint / span.frameTime;
            std::swap(diff, previous);
        });
    out.error.frames = frames;
    out.error.mean = sum / frames;
    out.error.max = maxError;
    out.error.velocity = frames > 1 ? velocitySum / (frames - 1) : 0.0;
    return out;
}

Reconstruction reconstruct(
    const Clip& clip, const Analysis& analysis, const std::vector<int>& keyposes)
{
    return reconstruct(clip, reconstructionSpan(analysis), keyposes);
}

Pose rebuiltPose(const Clip& clip, const std::vector<int>& keyposes, int frame)
{
    const std::vector<int> keys = cleanKeyposes(clip, keyposes);
    Pose out;
    if (keys.empty() || frame < 0 || frame >= clip.motion.frameCount())
        return restPose(clip.skeleton);
    rebuild(clip, keys, frame, frame,
        [&](int, const std::vector<Eigen::Vector3d>& positions) { out.positions = positions; });
    return out;
}

void rebuildLocal(const Clip& clip, const std::vector<int>& keyposes, int first, int last,
    const std::function<void(int frame, int keypose, const LocalPose& local)>& visit)
{
    const std::vector<int> keys = cleanKeyposes(clip, keyposes);
    first = std::max(first, 0);
    last = std::min(last, clip.motion.frameCount() - 1);
    if (keys.empty())
        return;
    LocalPose local;
    walk(
        clip, keys, first, last,
        [&](int f, const KeyState& k) { visit(f, k.frame, k.local); },
        [&](int f, const KeyState& a, const KeyState& b, const Segment& seg, double t) {
            interpolateLocal(a, b, seg, t, local);
            visit(f, -1, local);
        });
}

std::vector<int> uniformKeyposes(int first, int last, int count)
{
    std::vector<int> out;
    const long long span = last - first; // frames − 1
    if (count <= 0 || span < 0)
        return out;
    if (count == 1)
        return { first };
    if (count > span) { // as many as the frames: every frame
        for (int f = first; f <= last; ++f)
            out.push_back(f);
        return out;
    }
    for (long long i = 0; i < count; ++i) // round(i · span / (count − 1)), halves up
        out.push_back(first + int((2 * i * span + (count - 1)) / (2 * (count - 1))));
    return out;
}

} // namespace keypose
