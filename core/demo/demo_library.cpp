// The demo library's clips (demo_library.h): gaits for walks and runs, key-framed sequences for
// everything else, on the rigs of demo_rig.h.
//
// Key-framed clips move between key poses with zero velocity at each key (quintic ease in and
// out), so each key is a rest point of every joint: a keypose by construction. A foot whose
// target moves between two keys while on the ground steps (lifted on a sin² arc); a foot that
// does not move stays exactly planted (legs by IK). Jumps use quadratic easing in flight, so the
// pelvis follows a parabola, at rest only at the apex.
#include "core/demo/demo_library.h"

#include "core/demo/demo_rig.h"
#include "core/formats/asf_amc.h"
#include "core/formats/clip_writer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

namespace keypose::demo {

namespace {

namespace fs = std::filesystem;
using V = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

double smootherStep(double s)
{
    return s * s * s * (s * (6.0 * s - 15.0) + 10.0);
}
double smoothStep(double s)
{
    return s * s * (3.0 - 2.0 * s);
}

std::string madeBy()
{
    return "keypose demo-library " + std::to_string(kGeneratorVersion);
}

// ---- gaits ----

struct Gait {
    double cycle = 1.1; // s per two steps
    double stride = 1.13; // m per cycle
    double stance = 0.6; // fraction of the cycle a foot is planted
    double pelvis = 0.914;
    double bob = 0.025;
    double sway = 0.02;
    double yawAmp = 0.10;
    double lean = 0.05;
    double headPitch = -0.03;
    double armFlex = 0.0; // mean forward raise of the arms
    double armSwing = 0.35; // amplitude
    double elbow = 0.25;
    double elbowSwing = 0.35;
    double footLift = 0.10;
    double speed() const { return stride / cycle; }
};

// The ankle of a foot at gait phase `phase` (0 = its heel strike at time `strike`): planted for
// the stance, then swung to the next footprint with an ease-in/ease-out profile.
FootTarget ankleAt(
    const Gait& g, double x, double zOffset, double ankleHeight, double phase, double strike)
{
    FootTarget t;
    const double plantZ = g.speed() * strike + 0.5 * g.stance * g.stride + zOffset;
    if (phase < g.stance) {
        t.ankle = V(x, ankleHeight, plantZ);
        return t;
    }
    const double s = (phase - g.stance) / (1.0 - g.stance);
    t.ankle = V(x, ankleHeight + g.footLift * std::pow(std::sin(kPi * s), 2),
        plantZ + g.stride * smoothStep(s));
    t.pitch = 0.35 * std::sin(2.0 * kPi * s) * std::sin(kPi * s);
    return t;
}

double frac(double x)
{
    return x - std::floor(x);
}

BodyPose gaitPose(const Rig& rig, const Gait& g, double tau)
{
    BodyPose p;
    const double cycles = tau / g.cycle;
    const double phaseL = frac(cycles);
    const double phaseR = frac(cycles - 0.5);
    const double strikeL = std::floor(cycles) * g.cycle;
    const double strikeR = (std::floor(cycles - 0.5) + 0.5) * g.cycle;
    // Lowest in double support (walks) or at mid-stance (runs).
    const double low = g.stance >= 0.5 ? 0.5 * (g.stance - 0.5) : 0.5 * g.stance;
    const double w = 2.0 * kPi * phaseL;
    const double wl = w - 2.0 * kPi * low;
    p.pelvis = V(g.sway * std::sin(wl), g.pelvis - g.bob * std::cos(2.0 * wl), g.speed() * tau);
    p.yaw = -g.yawAmp * std::cos(w);
    p.roll = 0.03 * std::sin(2.0 * wl);
    p.bend = g.lean;
    p.twist = -1.3 * p.yaw;
    p.side = -0.5 * p.roll;
    p.headYaw = 0.3 * p.yaw;
    p.headPitch = g.headPitch;
    p.feet[0] = ankleAt(g, rig.hipHalfWidth, 0, rig.ankleHeight, phaseL, strikeL);
    p.feet[1] = ankleAt(g, -rig.hipHalfWidth, 0, rig.ankleHeight, phaseR, strikeR);
    const double swing = g.armSwing * std::cos(w); // + when the left leg is ahead
    for (int k = 0; k < 2; ++k) {
        const double flex = g.armFlex + (k == 0 ? -swing : swing);
        p.arms[k].flex = flex;
        p.arms[k].abduct = 0.12;
        p.arms[k].elbow = g.elbow + g.elbowSwing * std::max(0.0, flex - g.armFlex);
        p.arms[k].wrist = 0.1;
    }
    return p;
}

struct Generated {
    Clip clip;
    std::vector<int> truth;
};

// Heel strikes (both feet) at gait times k·cycle/2, as frames of a clip sampled at `tauOfFrame`.
std::vector<int> strikeFrames(const std::vector<double>& tauOfFrame, double cycle, double margin)
{
    std::vector<int> frames;
    const int n = static_cast<int>(tauOfFrame.size());
    if (n < 2)
        return frames;
    for (int k = 0;; ++k) {
        const double tau = 0.5 * k * cycle;
        if (tau > tauOfFrame.back())
            break;
        // The first frame at or after the strike, or the nearer of the two around it.
        const auto it = std::lower_bound(tauOfFrame.begin(), tauOfFrame.end(), tau);
        if (it == tauOfFrame.end())
            break;
        int f = static_cast<int>(it - tauOfFrame.begin());
        if (f > 0 && tau - tauOfFrame[f - 1] < tauOfFrame[f] - tau)
            --f;
        if (f >= margin && f < n - margin && (frames.empty() || f > frames.back()))
            frames.push_back(f);
    }
    return frames;
}

Generated walkClip(
    const Rig& rig, const Gait& g, double seconds, double fps, const std::string& name)
{
    const int n = static_cast<int>(std::lround(seconds * fps));
    std::vector<BodyPose> poses;
    std::vector<double> taus;
    for (int f = 0; f < n; ++f) {
        taus.push_back(f / fps);
        poses.push_back(gaitPose(rig, g, taus.back()));
    }
    Generated out { clipFromPoses(rig, poses, fps, name), {} };
    out.truth = strikeFrames(taus, g.cycle, 0.4 * fps);
    return out;
}

// Standing, then walking `cycles` gait cycles, then standing: the gait clock runs at a rate that
// eases from 0 to 1 and back, and stops at a double-support phase, so both feet stay planted.
Generated startWalkStop(const Rig& rig, const Gait& g, double fps, const std::string& name)
{
    const double before = 1.2, ramp = 0.9, after = 1.3;
    const double cycles = 4.0;
    const double tau0 = 0.5 * (g.stance - 0.5) * g.cycle; // mid double support
    const double steady = cycles * g.cycle - ramp; // two half ramps add `ramp`
    const double total = before + 2 * ramp + steady + after;
    const int n = static_cast<int>(std::lround(total * fps));
    std::vector<BodyPose> poses;
    std::vector<double> taus;
    double tau = tau0;
    for (int f = 0; f < n; ++f) {
        const double t = f / fps;
        // Exact integral of the rate (smoothstep ramps) up to t.
        auto rampIntegral = [&](double s) { // ∫0^s smoothStep(u/ramp) du for s in [0, ramp]
            const double u = s / ramp;
            return ramp * (u * u * u - 0.5 * u * u * u * u);
        };
        double advanced = 0;
        if (t > before)
            advanced += rampIntegral(std::min(t - before, ramp));
        if (t > before + ramp)
            advanced += std::min(t - before - ramp, steady);
        const double down = before + ramp + steady;
        if (t > down) {
            const double s = std::min(t - down, ramp);
            advanced += s - (rampIntegral(ramp) - rampIntegral(ramp - s));
        }
        tau = tau0 + advanced;
        taus.push_back(tau);
        poses.push_back(gaitPose(rig, g, tau));
    }
    Generated out { clipFromPoses(rig, poses, fps, name), {} };
    // Strikes while walking: after the clock has started and before it stops.
    for (int f : strikeFrames(taus, g.cycle, 0.4 * fps))
        if (taus[f] > tau0 + 0.25 * g.cycle && taus[f] < taus.back() - 0.25 * g.cycle)
            out.truth.push_back(f);
    return out;
}

// A four-legged gait: the feet in `offsets` (phase of each foot slot 0 FL, 1 FR, 2 HL, 3 HR).
Generated fourLeggedClip(const Rig& rig, const Gait& g, const std::array<double, 4>& offsets,
    double seconds, double fps, const std::string& name)
{
    const int n = static_cast<int>(std::lround(seconds * fps));
    std::vector<BodyPose> poses;
    std::vector<double> taus;
    for (int f = 0; f < n; ++f) {
        const double tau = f / fps;
        taus.push_back(tau);
        BodyPose p;
        const double w = 2.0 * kPi * tau / g.cycle;
        p.pelvis = V(0, g.pelvis - g.bob * std::cos(2.0 * w), g.speed() * tau);
        p.roll = 0.02 * std::sin(w);
        p.headPitch = -0.15 + 0.05 * std::cos(2.0 * w);
        p.tail = 0.35 + 0.1 * std::sin(w);
        for (int k = 0; k < 4; ++k) {
            const double c = tau / g.cycle - offsets[k];
            const double x = (k % 2 == 0 ? 1.0 : -1.0) * rig.hipHalfWidth;
            const double z = k < 2 ? 0.5 : 0.0; // the chest is 0.5 m ahead of the body
            p.feet[k] = ankleAt(
                g, x, z, rig.ankleHeight, frac(c), (std::floor(c) + offsets[k]) * g.cycle);
        }
        poses.push_back(p);
    }
    Generated out { clipFromPoses(rig, poses, fps, name), {} };
    // Footfalls of the hind feet (slots 2 and 3).
    std::vector<int> frames;
    for (int k : { 2, 3 })
        for (int c = 0;; ++c) {
            const double tau = (c + offsets[k]) * g.cycle;
            const int f = static_cast<int>(std::lround(tau * fps));
            if (f >= n - 0.4 * fps)
                break;
            if (f >= 0.4 * fps)
                frames.push_back(f);
        }
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    out.truth = frames;
    return out;
}

// ---- key-framed sequences ----

enum class Ease { InOut, In, Out };

struct Key {
    BodyPose pose;
    double seconds = 0.5; // to reach it from the previous key
    Ease ease = Ease::InOut;
    double hold = 0; // seconds held still after arriving
    double lift = 0.10; // step height of a foot that moves on the ground
};

double eased(Ease e, double s)
{
    switch (e) {
    case Ease::InOut:
        return smootherStep(s);
    case Ease::In:
        return s * s;
    case Ease::Out:
        return 1.0 - (1.0 - s) * (1.0 - s);
    }
    return s;
}

Generated keyframed(const Rig& rig, const BodyPose& start, double startHold,
    const std::vector<Key>& keys, double fps, const std::string& name)
{
    std::vector<BodyPose> poses;
    std::vector<int> truth;
    const int hold0 = static_cast<int>(std::lround(startHold * fps));
    for (int f = 0; f <= hold0; ++f)
        poses.push_back(start);
    BodyPose prev = start;
    for (std::size_t i = 0; i < keys.size(); ++i) {
        const Key& k = keys[i];
        const int frames = std::max(1, static_cast<int>(std::lround(k.seconds * fps)));
        for (int f = 1; f <= frames; ++f) {
            const double w = eased(k.ease, static_cast<double>(f) / frames);
            BodyPose p = mix(prev, k.pose, w);
            for (int foot = 0; foot < 4; ++foot) {
                const V& a = prev.feet[foot].ankle;
                const V& b = k.pose.feet[foot].ankle;
                const bool grounded = std::abs(a.y() - rig.ankleHeight) < 1e-9
                    && std::abs(b.y() - rig.ankleHeight) < 1e-9;
                if (grounded && (b - a).norm() > 1e-3)
                    p.feet[foot].ankle.y() += k.lift * std::pow(std::sin(kPi * w), 2);
            }
            poses.push_back(p);
        }
        const int arrival = static_cast<int>(poses.size()) - 1;
        const int hold = static_cast<int>(std::lround(k.hold * fps));
        for (int f = 0; f < hold; ++f)
            poses.push_back(k.pose);
        // A key is at rest when it is reached and left with zero velocity; the last key is the
        // clip's end, not a keypose of its own.
        const bool arrivesAtRest = k.ease != Ease::In;
        const bool leavesAtRest = hold > 0 || i + 1 == keys.size() || keys[i + 1].ease != Ease::Out;
        if (arrivesAtRest && leavesAtRest && i + 1 < keys.size())
            truth.push_back(arrival + hold / 2);
        prev = k.pose;
    }
    return { clipFromPoses(rig, poses, fps, name), truth };
}

// ---- the poses ----

BodyPose withArms(BodyPose p, int arm, double flex, double abduct, double elbow, double twist = 0)
{
    p.arms[arm] = { flex, abduct, twist, elbow, 0.0 };
    return p;
}

BodyPose guardPose(const Rig& rig)
{
    BodyPose p = standingPose(rig);
    p.pelvis.y() -= 0.04;
    p.feet[0].ankle = V(rig.hipHalfWidth + 0.03, rig.ankleHeight, 0.14);
    p.feet[1].ankle = V(-rig.hipHalfWidth - 0.03, rig.ankleHeight, -0.12);
    p.yaw = -0.25;
    p.twist = 0.15;
    p.bend = 0.08;
    for (int k = 0; k < 2; ++k)
        p.arms[k] = { 0.75, 0.15, 0.0, 2.0, 0.1 };
    return p;
}

std::vector<Key> punchKeys(const Rig& rig, const std::string& order)
{
    const BodyPose guard = guardPose(rig);
    std::vector<Key> keys;
    keys.push_back({ guard, 0.8 });
    for (char c : order) {
        const int arm = c == 'L' ? 0 : 1;
        BodyPose punch = guard;
        punch.arms[arm] = { 1.45, -0.12, 0.0, 0.05, 0.0 };
        punch.twist = arm == 1 ? 0.5 : -0.05; // the rear hand drives the hips round
        punch.yaw = arm == 1 ? 0.05 : -0.3;
        keys.push_back({ punch, 0.2 });
        keys.push_back({ guard, 0.3 });
    }
    keys.push_back({ standingPose(rig), 0.8, Ease::InOut, 0.6 });
    return keys;
}

std::vector<Key> waveKeys(const Rig& rig)
{
    const BodyPose stand = standingPose(rig);
    BodyPose up = withArms(stand, 1, 0.35, 2.3, 0.7);
    up.side = 0.05;
    up.headYaw = -0.1;
    std::vector<Key> keys = { { up, 0.8 } };
    for (int i = 0; i < 4; ++i) {
        keys.push_back({ withArms(up, 1, 0.35, 2.0, 0.5, 0.55), 0.3 });
        keys.push_back({ withArms(up, 1, 0.35, 2.4, 0.8, -0.45), 0.3 });
    }
    keys.push_back({ up, 0.25 });
    keys.push_back({ stand, 0.8, Ease::InOut, 0.6 });
    return keys;
}

std::vector<Key> sitToStandKeys(const Rig& rig)
{
    const BodyPose stand = standingPose(rig);
    BodyPose seated = stand;
    seated.pelvis = V(0, rig.ankleHeight + 0.46, -0.32);
    seated.bend = 0.2;
    seated.headPitch = -0.1;
    for (int k = 0; k < 2; ++k)
        seated.arms[k] = { 0.9, 0.2, 0.0, 0.6, 0.0 };
    BodyPose lean = seated;
    lean.pelvis = V(0, rig.ankleHeight + 0.5, -0.25);
    lean.bend = 0.75;
    lean.headPitch = -0.45;
    for (int k = 0; k < 2; ++k)
        lean.arms[k] = { 1.2, 0.2, 0.0, 0.3, 0.0 };
    return { { seated, 1.1, Ease::InOut, 0.3 }, { lean, 0.5 }, { stand, 0.8 },
        { seated, 1.1, Ease::InOut, 0.3 }, { lean, 0.5 }, { stand, 0.8, Ease::InOut, 0.8 } };
}

std::vector<Key> jumpKeys(const Rig& rig)
{
    const BodyPose stand = standingPose(rig);
    std::vector<Key> keys;
    double z = 0;
    for (int jump = 0; jump < 3; ++jump) {
        const double forward = jump == 2 ? 0.6 : 0.0;
        auto at = [&](BodyPose p, double dz) {
            p.pelvis.z() += dz;
            for (int k = 0; k < 2; ++k)
                p.feet[k].ankle.z() += dz;
            return p;
        };
        BodyPose crouch = stand;
        crouch.pelvis.y() = 0.70;
        crouch.pelvis.z() -= 0.08;
        crouch.bend = 0.45;
        crouch.headPitch = -0.3;
        for (int k = 0; k < 2; ++k)
            crouch.arms[k] = { -0.7, 0.15, 0.0, 0.3, 0.0 };
        BodyPose takeoff = stand;
        takeoff.pelvis.y() = rig.ankleHeight + 0.068 + 0.995 * rig.legLength;
        takeoff.bend = 0.1;
        for (int k = 0; k < 2; ++k)
            takeoff.arms[k] = { 1.6, 0.15, 0.0, 0.2, 0.0 };
        const double height = 0.28;
        BodyPose apex = takeoff;
        apex.pelvis.y() += height;
        for (int k = 0; k < 2; ++k) {
            apex.feet[k].ankle.y() += height + 0.06; // knees drawn up a little
            apex.arms[k] = { 2.2, 0.25, 0.0, 0.3, 0.0 };
        }
        BodyPose land = takeoff;
        for (int k = 0; k < 2; ++k)
            land.arms[k] = { 1.0, 0.2, 0.0, 0.3, 0.0 };
        BodyPose absorb = crouch;
        absorb.pelvis.y() = 0.74;
        for (int k = 0; k < 2; ++k)
            absorb.arms[k] = { 0.9, 0.2, 0.0, 0.5, 0.0 };
        const double flight = std::sqrt(2.0 * height / 9.81); // s, up or down
        keys.push_back({ at(crouch, z), 0.7 });
        keys.push_back({ at(takeoff, z), 0.22, Ease::In });
        keys.push_back({ at(apex, z + 0.5 * forward), flight, Ease::Out });
        z += forward;
        keys.push_back({ at(land, z), flight, Ease::In });
        keys.push_back({ at(absorb, z), 0.25, Ease::Out });
        keys.push_back({ at(stand, z), 0.7, Ease::InOut, jump == 2 ? 0.6 : 0.0 });
    }
    return keys;
}

std::vector<Key> turnKeys(const Rig& rig)
{
    const BodyPose stand = standingPose(rig);
    // A foot's place when the body faces `yaw`: its standing place turned about the pelvis.
    auto foot = [&](int k, double yaw) {
        FootTarget t;
        t.ankle = Eigen::AngleAxisd(yaw, V::UnitY()) * stand.feet[k].ankle;
        t.yaw = yaw;
        return t;
    };
    auto pose = [&](double pelvisYaw, double leftYaw, double rightYaw) {
        BodyPose p = stand;
        p.yaw = pelvisYaw;
        p.headYaw = 0.3 * (leftYaw + rightYaw - 2 * pelvisYaw);
        p.feet[0] = foot(0, leftYaw);
        p.feet[1] = foot(1, rightYaw);
        return p;
    };
    const double q = kPi / 4;
    return {
        { pose(0.4 * q, q, 0), 0.45, Ease::InOut, 0, 0.06 },
        { pose(2 * q, q, 2 * q), 0.45, Ease::InOut, 0, 0.06 },
        { pose(2 * q, 2 * q, 2 * q), 0.45, Ease::InOut, 0.3, 0.06 },
        { pose(3 * q, 3 * q, 2 * q), 0.45, Ease::InOut, 0, 0.06 },
        { pose(4 * q, 3 * q, 4 * q), 0.45, Ease::InOut, 0, 0.06 },
        { pose(4 * q, 4 * q, 4 * q), 0.45, Ease::InOut, 0.3, 0.06 },
        { pose(2.6 * q, 4 * q, 2 * q), 0.5, Ease::InOut, 0, 0.06 },
        { pose(2 * q, 2 * q, 2 * q), 0.5, Ease::InOut, 0.3, 0.06 },
        { pose(0.6 * q, 2 * q, 0), 0.5, Ease::InOut, 0, 0.06 },
        { pose(0, 0, 0), 0.5, Ease::InOut, 0.6, 0.06 },
    };
}

std::vector<Key> idleKeys(const Rig& rig)
{
    const BodyPose stand = standingPose(rig);
    auto shift = [&](double s) {
        BodyPose p = stand;
        p.pelvis.x() += s * 0.055;
        p.pelvis.y() -= 0.01;
        p.roll = -s * 0.05;
        p.side = s * 0.06;
        p.headYaw = s * 0.15;
        return p;
    };
    BodyPose fold = stand;
    fold.arms[0] = { 0.6, -0.1, 0.0, 1.9, 0.0 };
    fold.arms[1] = { 0.6, -0.05, 0.0, 1.8, 0.0 };
    fold.pelvis.y() -= 0.005;
    return { { shift(1), 1.2, Ease::InOut, 0.8 }, { shift(-1), 1.6, Ease::InOut, 0.8 },
        { fold, 1.2, Ease::InOut, 1.0 }, { shift(1), 1.4, Ease::InOut, 0.8 },
        { stand, 1.2, Ease::InOut, 0.8 } };
}

BodyPose tPose(const Rig& rig)
{
    BodyPose p = standingPose(rig);
    for (int k = 0; k < 2; ++k)
        p.arms[k] = { 0.0, kPi / 2, 0.0, 0.0, 0.0 };
    return p;
}

// ---- the catalogue ----

Gait walkGait(double cycle, double stride, double stance = 0.6)
{
    Gait g;
    g.cycle = cycle;
    g.stride = stride;
    g.stance = stance;
    return g;
}

Gait sneakGait(double cycle, double stride)
{
    Gait g = walkGait(cycle, stride, 0.65);
    g.pelvis = 0.84;
    g.bob = 0.012;
    g.lean = 0.35;
    g.headPitch = -0.3;
    g.armFlex = 0.45;
    g.armSwing = 0.15;
    g.elbow = 1.3;
    g.elbowSwing = 0.1;
    g.footLift = 0.07;
    g.yawAmp = 0.06;
    return g;
}

Gait runGait()
{
    Gait g = walkGait(0.68, 1.9, 0.36);
    g.pelvis = 0.875;
    g.bob = 0.03;
    g.lean = 0.15;
    g.armFlex = 0.25;
    g.armSwing = 0.55;
    g.elbow = 1.45;
    g.elbowSwing = 0.1;
    g.footLift = 0.18;
    g.yawAmp = 0.12;
    return g;
}

DemoClip make(const std::string& file, const std::string& layout, const std::string& category,
    const std::string& description, const std::string& method, Generated g)
{
    DemoClip d;
    d.file = file;
    d.layout = layout;
    d.description = description;
    d.clip = std::move(g.clip);
    d.clip.path = file;
    d.truth.clip = file;
    d.truth.category = category;
    d.truth.frames = std::move(g.truth);
    d.truth.madeBy = madeBy();
    d.truth.method = method;
    return d;
}

const char* const kStrikes = "heel strikes of both feet, as the gait generator placed them";
const char* const kRests = "every key pose at which the generated motion comes to rest";

} // namespace

std::vector<DemoClip> makeDemoClips()
{
    const Rig cmu = cmuRig();
    const Rig mixamo = mixamoRig();
    const Rig asf = cmuAsfRig();
    const Rig creature = fourLeggedRig();
    const double fps = 120.0;
    std::vector<DemoClip> clips;
    auto walk = [&](const std::string& file, const Rig& rig, const Gait& g, double seconds,
                    double rate, const std::string& what) {
        clips.push_back(
            make(file, rig.layout, "walk", what, kStrikes, walkClip(rig, g, seconds, rate, file)));
    };
    auto keys = [&](const std::string& file, const Rig& rig, const std::string& category,
                    const std::vector<Key>& k, double rate, const std::string& what,
                    const BodyPose* start = nullptr, double hold = 0.6) {
        clips.push_back(make(file, rig.layout, category, what, kRests,
            keyframed(rig, start ? *start : standingPose(rig), hold, k, rate, file)));
    };

    walk("walk_slow.bvh", cmu, walkGait(1.3, 1.0), 8.0, fps, "Walk, slow (0.77 m/s)");
    walk("walk.bvh", cmu, walkGait(1.1, 1.13), 7.0, fps, "Walk (1.03 m/s)");
    walk(
        "walk_fast.bvh", cmu,
        [] {
            Gait g = walkGait(0.9, 1.34, 0.58);
            g.pelvis = 0.89;
            g.bob = 0.02;
            g.armSwing = 0.5;
            return g;
        }(),
        6.0, fps, "Walk, fast (1.49 m/s)");
    walk("sneak.bvh", cmu, sneakGait(1.4, 0.8), 8.0, fps, "Sneaking walk, crouched (0.57 m/s)");
    walk("sneak_fast.bvh", cmu, sneakGait(1.1, 0.95), 7.0, fps,
        "Sneaking walk, crouched, faster (0.86 m/s)");
    clips.push_back(make("run.bvh", "cmu", "walk", "Run (2.8 m/s), flight between the steps",
        "foot strikes of both feet, as the gait generator placed them",
        walkClip(cmu, runGait(), 5.0, fps, "run.bvh")));
    clips.push_back(
        make("start_walk_stop.bvh", "cmu", "walk", "Standing, four gait cycles, standing again",
            kStrikes, startWalkStop(cmu, walkGait(1.1, 1.13), fps, "start_walk_stop.bvh")));
    keys("jumps.bvh", cmu, "jump", jumpKeys(cmu), fps,
        "Two jumps in place and one forward: crouch, apex, landing");
    keys("wave.bvh", cmu, "wave", waveKeys(cmu), fps, "Waving with the right hand");
    keys("punches.bvh", cmu, "punch", punchKeys(cmu, "LRLLRRLR"), fps,
        "Punches from a guard: jabs (left) and crosses (right)");
    {
        DemoClip m = make("punches_mirrored.bvh", "cmu", "punch",
            "The punches mirrored left to right (for mirrored pose search)", kRests,
            { mirroredClip(clips.back().clip), clips.back().truth.frames });
        clips.push_back(std::move(m));
    }
    keys("turns.bvh", cmu, "turn", turnKeys(cmu), fps,
        "Turning on the spot: 180° left in steps, then back");
    keys("sit_to_stand.bvh", cmu, "sit-to-stand", sitToStandKeys(cmu), fps,
        "Sitting down and standing up, twice");
    keys("idle.bvh", cmu, "idle", idleKeys(cmu), fps,
        "Standing idle: weight shifts and folded arms, held");
    {
        const BodyPose t = tPose(cmu);
        std::vector<Key> k = { { standingPose(cmu), 0.9 } };
        const std::vector<Key> punches = punchKeys(cmu, "RLRL");
        k.insert(k.end(), punches.begin(), punches.end());
        Generated g = keyframed(cmu, t, 1.5, k, fps, "tpose_punches.bvh");
        // The T-pose and the way out of it are the lead-in, not keyposes.
        g.truth.erase(g.truth.begin());
        clips.push_back(make("tpose_punches.bvh", "cmu", "punch",
            "A CMU-style T-pose lead-in, then punches", kRests, std::move(g)));
    }
    {
        const DemoClip& base = clips[1]; // walk.bvh
        clips.push_back(make("walk_z_up.bvh", "cmu", "walk", "The walk in a Z-up frame", kStrikes,
            { zUpClip(base.clip), base.truth.frames }));
        clips.push_back(make("walk_x100.bvh", "cmu", "walk",
            "The walk with every length × 100 (units of 0.56 mm)", kStrikes,
            { scaledClip(base.clip, 100.0), base.truth.frames }));
    }
    {
        DemoClip d = make("cmu_walk.amc", "cmu-asf", "walk", "A walk as a CMU ASF/AMC pair",
            kStrikes, walkClip(asf, walkGait(1.2, 1.1), 7.0, fps, "cmu_walk.amc"));
        d.skeletonFile = "cmu.asf";
        clips.push_back(std::move(d));
    }
    walk(
        "mixamo_walk.bvh", mixamo,
        [] {
            Gait g = walkGait(1.05, 1.2);
            g.armSwing = 0.45;
            g.lean = 0.02;
            return g;
        }(),
        7.0, 60.0, "Walk on a Mixamo-style rig (T-pose rest, centimetres, 60 fps)");
    clips.push_back(make("mixamo_run.bvh", "mixamo", "walk", "Run on a Mixamo-style rig (60 fps)",
        "foot strikes of both feet, as the gait generator placed them",
        walkClip(mixamo, runGait(), 5.0, 60.0, "mixamo_run.bvh")));
    keys("mixamo_wave.bvh", mixamo, "wave", waveKeys(mixamo), 60.0,
        "Waving on a Mixamo-style rig (60 fps)");
    keys("mixamo_sit_to_stand.bvh", mixamo, "sit-to-stand", sitToStandKeys(mixamo), 60.0,
        "Sitting down and standing up on a Mixamo-style rig (60 fps)");
    {
        Gait g = walkGait(1.0, 0.45, 0.7);
        g.pelvis = creature.standingPelvis;
        g.bob = 0.008;
        g.footLift = 0.06;
        clips.push_back(make("creature_walk.bvh", "four-legged", "walk",
            "A four-legged creature walking (a generic, non-human rig)",
            "footfalls of the hind feet, as the gait generator placed them",
            fourLeggedClip(creature, g, { 0.25, 0.75, 0.0, 0.5 }, 7.0, fps, "creature_walk.bvh")));
        Gait t = walkGait(0.7, 0.5, 0.55);
        t.pelvis = creature.standingPelvis;
        t.bob = 0.012;
        t.footLift = 0.08;
        clips.push_back(make("creature_trot.bvh", "four-legged", "walk",
            "A four-legged creature trotting (diagonal pairs)",
            "footfalls of the hind feet, as the gait generator placed them",
            fourLeggedClip(creature, t, { 0.0, 0.5, 0.5, 0.0 }, 6.0, fps, "creature_trot.bvh")));
    }
    std::sort(clips.begin(), clips.end(),
        [](const DemoClip& a, const DemoClip& b) { return a.file < b.file; });
    return clips;
}

namespace {

std::string readmeFirstLine()
{
    return "Keypose demo library, generator version " + std::to_string(kGeneratorVersion);
}

std::string firstLine(const fs::path& file)
{
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    return line;
}

// The clip files README.txt lists ("FILE  description" lines after the header).
std::vector<std::string> listedClips(const fs::path& readme)
{
    std::vector<std::string> files;
    std::ifstream in(readme);
    std::string line;
    while (std::getline(in, line)) {
        const auto gap = line.find("  ");
        if (gap == std::string::npos || gap == 0)
            continue;
        const std::string file = line.substr(0, gap);
        if (file.find('/') == std::string::npos
            && (file.ends_with(".bvh") || file.ends_with(".amc")))
            files.push_back(file);
    }
    return files;
}

} // namespace

int writeDemoLibrary(const std::string& dir)
{
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        throw std::runtime_error(dir + ": could not create the folder (" + ec.message() + ")");
    const std::vector<DemoClip> clips = makeDemoClips();
    std::string readme = readmeFirstLine()
        + "\n\n"
          "Generated by Keypose (keypose-cli demo-library, or the app's first run); no captured\n"
          "data. Each clip has its exact ground truth beside it (<clip>.truth.json). Open your "
          "own\n"
          "folder with File > Open Folder as Library..., by dropping it onto the window, or with\n"
          "`keypose DIR`.\n\n";
    for (const DemoClip& c : clips) {
        const fs::path path = fs::path(dir) / c.file;
        if (!c.skeletonFile.empty()) {
            const AsfAmcText text = asfAmcText(c.clip, "keypose-demo");
            writeFileAtomically((fs::path(dir) / c.skeletonFile).string(), text.asf);
            writeFileAtomically(path.string(), text.amc);
        } else {
            writeFileAtomically(path.string(), bvhText(c.clip));
        }
        saveTruth(truthPathFor(path.string()), c.truth);
        readme += c.file + "  " + c.description + "\n";
    }
    writeFileAtomically((fs::path(dir) / "README.txt").string(), readme);
    return static_cast<int>(clips.size());
}

bool isDemoLibrary(const std::string& dir)
{
    return firstLine(fs::path(dir) / "README.txt").rfind("Keypose demo library", 0) == 0;
}

bool isCurrentDemoLibrary(const std::string& dir)
{
    // This generator version wrote README.txt last, listing every clip: its list is the version's
    // (checking it costs no generation, so a start with the demo library stays instant).
    const fs::path readme = fs::path(dir) / "README.txt";
    if (firstLine(readme) != readmeFirstLine())
        return false;
    const std::vector<std::string> clips = listedClips(readme);
    if (clips.empty())
        return false;
    for (const std::string& f : clips) {
        const fs::path clip = fs::path(dir) / f;
        if (!fs::exists(clip) || !fs::exists(truthPathFor(clip.string())))
            return false;
        if (f.ends_with(".amc")) {
            try {
                findAsfFor(clip.string());
            } catch (const std::exception&) {
                return false;
            }
        }
    }
    return true;
}

bool ensureDemoLibrary(const std::string& dir)
{
    if (isCurrentDemoLibrary(dir))
        return false;
    writeDemoLibrary(dir);
    return true;
}

} // namespace keypose::demo
