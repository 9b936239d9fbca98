// Rigs and posing for the demo library (demo_rig.h). The body's proportions are the demo walk's
// (core/model/demo_clip.cpp): 1.65 m tall, legs 0.85 m from hip joint to ankle.
#include "core/demo/demo_rig.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace keypose::demo {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCmuUnit = 0.0254 / 0.45; // metres per ASF length unit (CMU)

// The body, metres (the demo walk's figures × kCmuUnit).
constexpr double kHipHalf = 1.6 * kCmuUnit;
constexpr double kHipDrop = 1.2 * kCmuUnit;
constexpr double kThigh = 7.6 * kCmuUnit;
constexpr double kShin = 7.4 * kCmuUnit;
constexpr double kAnkle = 1.1 * kCmuUnit;

using V = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;

M3 rotX(double a)
{
    return Eigen::AngleAxisd(a, V::UnitX()).matrix();
}
M3 rotY(double a)
{
    return Eigen::AngleAxisd(a, V::UnitY()).matrix();
}
M3 rotZ(double a)
{
    return Eigen::AngleAxisd(a, V::UnitZ()).matrix();
}

// R = Rz(z) Ry(y) Rx(x) → (z, y, x) in degrees, the channel order Z Y X.
V zyxDegrees(const M3& r)
{
    const double y = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
    const V rad(std::atan2(r(1, 0), r(0, 0)), y, std::atan2(r(2, 1), r(2, 2)));
    return rad * (180.0 / kPi);
}

M3 fromZyxDegrees(const float* zyx)
{
    const double k = kPi / 180.0;
    return rotZ(zyx[0] * k) * rotY(zyx[1] * k) * rotX(zyx[2] * k);
}

const std::vector<Channel> kZyx = { Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };
const std::vector<Channel> kRootChannels = { Channel::Xposition, Channel::Yposition,
    Channel::Zposition, Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };

// Builds a rig in metres; offsets are divided by the unit as joints are added.
struct Builder {
    Rig rig;
    int add(const std::string& name, int parent, const V& metres, Segment seg = Segment::Fixed,
        int index = 0, double fraction = 1.0, bool rotates = true)
    {
        const V offset = metres / rig.unitToMetres;
        const int j = parent < 0
            ? rig.skeleton.addJoint(name, -1, offset, kRootChannels)
            : rig.skeleton.addJoint(name, parent, offset, rotates ? kZyx : std::vector<Channel> {});
        rig.joints.push_back({ seg, index, fraction, M3::Identity() });
        return j;
    }
    int end(int parent, const V& metres)
    {
        const int j = rig.skeleton.addJoint(
            rig.skeleton.names[parent] + "_End", parent, metres / rig.unitToMetres, {}, true);
        rig.joints.push_back({});
        return j;
    }
};

void setHuman(Rig& rig)
{
    rig.ankleHeight = kAnkle;
    rig.hipHalfWidth = kHipHalf;
    rig.legLength = kThigh + kShin;
    rig.standingPelvis = kAnkle + kHipDrop + 0.985 * (kThigh + kShin);
}

// Two-bone IK: hip, ankle target, bone lengths, the knee's hinge axis (lateral). The knee bends
// towards +forward (sign +1) or backward (−1), forward = axis × up. Returns world rotations whose
// −Y runs along each bone and whose X is the hinge axis.
void solveLeg(const V& hip, const V& ankle, double l1, double l2, const V& hingeAxis, double sign,
    M3& thigh, M3& shin)
{
    const V d = ankle - hip;
    const double reach = std::clamp(d.norm(), 1e-6, 0.9999 * (l1 + l2));
    const V dir = d.normalized();
    V axis = hingeAxis - hingeAxis.dot(dir) * dir;
    axis.normalize();
    const double cosA = (l1 * l1 + reach * reach - l2 * l2) / (2.0 * l1 * reach);
    const double alpha = std::acos(std::clamp(cosA, -1.0, 1.0));
    const V thighDir = Eigen::AngleAxisd(-sign * alpha, axis) * dir;
    const V knee = hip + l1 * thighDir;
    const V shinDir = (hip + reach * dir - knee).normalized();
    auto frame = [&](const V& boneDir) -> M3 {
        M3 m;
        const V y = -boneDir;
        const V x = (axis - axis.dot(y) * y).normalized();
        m.col(0) = x;
        m.col(1) = y;
        m.col(2) = x.cross(y);
        return m;
    };
    thigh = frame(thighDir);
    shin = frame(shinDir);
}

double lerp(double a, double b, double w)
{
    return a + w * (b - a);
}

} // namespace

BodyPose mix(const BodyPose& a, const BodyPose& b, double w)
{
    BodyPose r;
    r.pelvis = a.pelvis + w * (b.pelvis - a.pelvis);
    r.yaw = lerp(a.yaw, b.yaw, w);
    r.pitch = lerp(a.pitch, b.pitch, w);
    r.roll = lerp(a.roll, b.roll, w);
    r.bend = lerp(a.bend, b.bend, w);
    r.twist = lerp(a.twist, b.twist, w);
    r.side = lerp(a.side, b.side, w);
    r.headPitch = lerp(a.headPitch, b.headPitch, w);
    r.headYaw = lerp(a.headYaw, b.headYaw, w);
    for (int k = 0; k < 2; ++k) {
        r.arms[k].flex = lerp(a.arms[k].flex, b.arms[k].flex, w);
        r.arms[k].abduct = lerp(a.arms[k].abduct, b.arms[k].abduct, w);
        r.arms[k].twist = lerp(a.arms[k].twist, b.arms[k].twist, w);
        r.arms[k].elbow = lerp(a.arms[k].elbow, b.arms[k].elbow, w);
        r.arms[k].wrist = lerp(a.arms[k].wrist, b.arms[k].wrist, w);
    }
    for (int k = 0; k < 4; ++k) {
        r.feet[k].ankle = a.feet[k].ankle + w * (b.feet[k].ankle - a.feet[k].ankle);
        r.feet[k].yaw = lerp(a.feet[k].yaw, b.feet[k].yaw, w);
        r.feet[k].pitch = lerp(a.feet[k].pitch, b.feet[k].pitch, w);
    }
    r.tail = lerp(a.tail, b.tail, w);
    return r;
}

Rig cmuRig()
{
    Builder b;
    b.rig.layout = "cmu";
    b.rig.unitToMetres = kCmuUnit;
    const double u = kCmuUnit;
    const int hips = b.add("Hips", -1, V(0, 0, 0), Segment::Pelvis);
    for (int side : { 0, 1 }) {
        const double s = side == 0 ? 1.0 : -1.0;
        const std::string L = side == 0 ? "Left" : "Right";
        const int hj = b.add(side == 0 ? "LHipJoint" : "RHipJoint", hips, V(0, 0, 0));
        const int up = b.add(L + "UpLeg", hj, V(s * kHipHalf, -kHipDrop, 0), Segment::Thigh, side);
        const int kn = b.add(L + "Leg", up, V(0, -kThigh, 0), Segment::Shin, side);
        const int an = b.add(L + "Foot", kn, V(0, -kShin, 0), Segment::Foot, side);
        const int to = b.add(L + "ToeBase", an, V(0, -1.0 * u, 2.2 * u));
        b.end(to, V(0, 0, 1.0 * u));
    }
    const int lowerBack = b.add("LowerBack", hips, V(0, 0.6 * u, -0.1 * u), Segment::Spine, 0, 0.3);
    const int spine = b.add("Spine", lowerBack, V(0, 2.2 * u, 0), Segment::Spine, 0, 0.65);
    const int spine1 = b.add("Spine1", spine, V(0, 2.2 * u, 0), Segment::Spine, 0, 1.0);
    const int neck = b.add("Neck", spine1, V(0, 2.4 * u, 0.1 * u), Segment::Neck, 0, 0.4);
    const int neck1 = b.add("Neck1", neck, V(0, 1.0 * u, 0.2 * u), Segment::Neck, 0, 0.7);
    const int head = b.add("Head", neck1, V(0, 1.0 * u, 0.1 * u), Segment::Neck, 0, 1.0);
    b.end(head, V(0, 2.6 * u, 0.1 * u));
    for (int side : { 0, 1 }) {
        const double s = side == 0 ? 1.0 : -1.0;
        const std::string L = side == 0 ? "Left" : "Right";
        const int sh = b.add(L + "Shoulder", spine1, V(s * 0.4 * u, 2.0 * u, 0.1 * u));
        const int ar = b.add(L + "Arm", sh, V(s * 3.0 * u, 0.1 * u, 0), Segment::UpperArm, side);
        const int fo = b.add(L + "ForeArm", ar, V(0, -5.4 * u, 0), Segment::Forearm, side);
        const int ha = b.add(L + "Hand", fo, V(0, -4.6 * u, 0), Segment::Hand, side);
        const int fb = b.add(L + "FingerBase", ha, V(0, -0.9 * u, 0));
        const int ix = b.add(L + "HandIndex1", fb, V(0, -0.7 * u, 0));
        b.end(ix, V(0, -0.6 * u, 0));
        const int th = b.add(side == 0 ? "LThumb" : "RThumb", ha, V(0, -0.4 * u, 0.5 * u));
        b.end(th, V(0, -0.5 * u, 0.5 * u));
    }
    setHuman(b.rig);
    return b.rig;
}

Rig mixamoRig()
{
    Builder b;
    b.rig.layout = "mixamo";
    b.rig.unitToMetres = 0.01;
    const double u = kCmuUnit;
    const std::string p = "mixamorig:";
    const int hips = b.add(p + "Hips", -1, V(0, 0, 0), Segment::Pelvis);
    const int spine = b.add(p + "Spine", hips, V(0, 1.6 * u, -0.1 * u), Segment::Spine, 0, 0.35);
    const int spine1 = b.add(p + "Spine1", spine, V(0, 1.8 * u, 0), Segment::Spine, 0, 0.7);
    const int spine2 = b.add(p + "Spine2", spine1, V(0, 1.6 * u, 0), Segment::Spine, 0, 1.0);
    const int neck = b.add(p + "Neck", spine2, V(0, 2.4 * u, 0.2 * u), Segment::Neck, 0, 0.5);
    const int head = b.add(p + "Head", neck, V(0, 1.8 * u, 0.2 * u), Segment::Neck, 0, 1.0);
    b.end(head, V(0, 3.2 * u, 0.1 * u));
    for (int side : { 0, 1 }) {
        const double s = side == 0 ? 1.0 : -1.0;
        const std::string L = p + (side == 0 ? "Left" : "Right");
        const int sh = b.add(L + "Shoulder", spine2, V(s * 0.8 * u, 1.2 * u, 0.1 * u));
        // T-pose: the arm runs along ±X at rest.
        const int ar = b.add(L + "Arm", sh, V(s * 2.6 * u, -0.1 * u, 0), Segment::UpperArm, side);
        const int fo = b.add(L + "ForeArm", ar, V(s * 5.4 * u, 0, 0), Segment::Forearm, side);
        const int ha = b.add(L + "Hand", fo, V(s * 4.6 * u, 0, 0), Segment::Hand, side);
        const int ix = b.add(L + "HandIndex1", ha, V(s * 1.4 * u, 0, 0.1 * u));
        b.end(ix, V(s * 0.7 * u, 0, 0));
        for (int j : { ar, fo, ha })
            b.rig.joints[j].rest = rotZ(-s * kPi / 2);
    }
    for (int side : { 0, 1 }) {
        const double s = side == 0 ? 1.0 : -1.0;
        const std::string L = p + (side == 0 ? "Left" : "Right");
        const int up
            = b.add(L + "UpLeg", hips, V(s * kHipHalf, -kHipDrop, 0), Segment::Thigh, side);
        const int kn = b.add(L + "Leg", up, V(0, -kThigh, 0), Segment::Shin, side);
        const int an = b.add(L + "Foot", kn, V(0, -kShin, 0), Segment::Foot, side);
        const int to = b.add(L + "ToeBase", an, V(0, -1.0 * u, 2.2 * u));
        b.end(to, V(0, 0, 1.0 * u));
    }
    setHuman(b.rig);
    return b.rig;
}

Rig cmuAsfRig()
{
    // Joints as loadAsf builds them: each bone's joint at its start (the parent bone's tip), so a
    // joint's offset is its parent bone's vector; leaf bones get a "<bone>_End" tip.
    Builder b;
    b.rig.layout = "cmu-asf";
    b.rig.unitToMetres = kCmuUnit;
    const double u = kCmuUnit;
    const int root = b.add("root", -1, V(0, 0, 0), Segment::Pelvis);
    for (int side : { 0, 1 }) {
        const double s = side == 0 ? 1.0 : -1.0;
        const std::string l = side == 0 ? "l" : "r";
        const int hj = b.add(l + "hipjoint", root, V(0, 0, 0), Segment::Fixed, 0, 1.0, false);
        const int fe = b.add(l + "femur", hj, V(s * kHipHalf, -kHipDrop, 0), Segment::Thigh, side);
        const int ti = b.add(l + "tibia", fe, V(0, -kThigh, 0), Segment::Shin, side);
        const int fo = b.add(l + "foot", ti, V(0, -kShin, 0), Segment::Foot, side);
        const int to = b.add(l + "toes", fo, V(0, -1.0 * u, 2.2 * u));
        b.end(to, V(0, 0, 1.0 * u));
    }
    const int lb = b.add("lowerback", root, V(0, 0, 0), Segment::Spine, 0, 0.3);
    const int ub = b.add("upperback", lb, V(0, 2.8 * u, -0.1 * u), Segment::Spine, 0, 0.65);
    const int th = b.add("thorax", ub, V(0, 2.2 * u, 0), Segment::Spine, 0, 1.0);
    const V thoraxTip(0, 2.2 * u, 0);
    const int ln = b.add("lowerneck", th, thoraxTip, Segment::Neck, 0, 0.4);
    const int un = b.add("upperneck", ln, V(0, 2.4 * u, 0.1 * u), Segment::Neck, 0, 0.7);
    const int hd = b.add("head", un, V(0, 1.0 * u, 0.2 * u), Segment::Neck, 0, 1.0);
    b.end(hd, V(0, 3.6 * u, 0.2 * u));
    for (int side : { 0, 1 }) {
        const double s = side == 0 ? 1.0 : -1.0;
        const std::string l = side == 0 ? "l" : "r";
        const int cl = b.add(l + "clavicle", th, thoraxTip);
        const int hu
            = b.add(l + "humerus", cl, V(s * 3.4 * u, 2.0 * u, 0.1 * u), Segment::UpperArm, side);
        const int ra = b.add(l + "radius", hu, V(0, -5.4 * u, 0), Segment::Forearm, side);
        const int wr = b.add(l + "wrist", ra, V(0, -4.6 * u, 0), Segment::Hand, side);
        const int ha = b.add(l + "hand", wr, V(0, -0.9 * u, 0));
        b.end(ha, V(0, -1.3 * u, 0));
    }
    setHuman(b.rig);
    return b.rig;
}

Rig fourLeggedRig()
{
    Builder b;
    b.rig.layout = "four-legged";
    b.rig.unitToMetres = 1.0;
    const int body = b.add("body", -1, V(0, 0, 0), Segment::Pelvis);
    auto leg = [&](int parent, const std::string& where, int slot, double s) {
        const std::string side = s > 0 ? "_l" : "_r";
        const int up = b.add(
            where + "_leg_upper" + side, parent, V(s * 0.12, -0.05, 0), Segment::Thigh, slot);
        const int lo = b.add(where + "_leg_lower" + side, up, V(0, -0.24, 0), Segment::Shin, slot);
        const int ft = b.add(where + "_paw" + side, lo, V(0, -0.24, 0), Segment::Foot, slot);
        b.end(ft, V(0, -0.03, 0.07));
    };
    leg(body, "hind", 2, 1.0);
    leg(body, "hind", 3, -1.0);
    const int tail1 = b.add("tail_1", body, V(0, 0.04, -0.1), Segment::Tail, 0, 0.5);
    const int tail2 = b.add("tail_2", tail1, V(0, 0.02, -0.16), Segment::Tail, 0, 1.0);
    b.end(tail2, V(0, 0, -0.16));
    const int chest = b.add("chest", body, V(0, 0.02, 0.5), Segment::Spine, 0, 1.0);
    leg(chest, "front", 0, 1.0);
    leg(chest, "front", 1, -1.0);
    const int neck = b.add("neck", chest, V(0, 0.08, 0.1), Segment::Neck, 0, 0.5);
    const int head = b.add("head", neck, V(0, 0.14, 0.1), Segment::Neck, 0, 1.0);
    b.end(head, V(0, 0.02, 0.2));
    b.rig.ankleHeight = 0.03;
    b.rig.hipHalfWidth = 0.12;
    b.rig.legLength = 0.48;
    b.rig.standingPelvis = 0.03 + 0.05 + 0.88 * 0.48;
    return b.rig;
}

BodyPose standingPose(const Rig& rig)
{
    BodyPose p;
    p.pelvis = V(0, rig.standingPelvis, 0);
    p.feet[0].ankle = V(rig.hipHalfWidth, rig.ankleHeight, 0);
    p.feet[1].ankle = V(-rig.hipHalfWidth, rig.ankleHeight, 0);
    for (int k = 0; k < 2; ++k) {
        p.arms[k].abduct = 0.12;
        p.arms[k].elbow = 0.25;
    }
    return p;
}

void posePose(const Rig& rig, const BodyPose& pose, float* row)
{
    const Skeleton& s = rig.skeleton;
    const int n = s.jointCount();
    std::vector<M3> world(n); // actual world rotation (rest correction included)
    std::vector<V> position(n);
    std::array<M3, 4> shinWorld;
    const M3 pelvis = rotY(pose.yaw) * rotX(pose.pitch) * rotZ(pose.roll);
    auto spineAt = [&](double f) -> M3 {
        return pelvis * rotY(f * pose.twist) * rotX(f * pose.bend) * rotZ(f * pose.side);
    };
    const M3 chest = spineAt(1.0);
    auto upperArm = [&](int k) {
        const ArmPose& a = pose.arms[k];
        const double side = k == 0 ? 1.0 : -1.0;
        return M3(chest * rotZ(side * a.abduct) * rotX(-a.flex) * rotY(side * a.twist));
    };
    for (int j = 0; j < n; ++j) {
        const int p = s.parents[j];
        const RigJoint& rj = rig.joints[j];
        position[j]
            = p < 0 ? V(pose.pelvis / rig.unitToMetres) : V(position[p] + world[p] * s.offsets[j]);
        M3 w = M3::Identity();
        switch (rj.segment) {
        case Segment::Fixed:
            w = p < 0 ? M3::Identity() : world[p];
            break;
        case Segment::Pelvis:
            w = pelvis;
            break;
        case Segment::Spine:
            w = spineAt(rj.fraction);
            break;
        case Segment::Neck:
            w = chest * rotY(rj.fraction * pose.headYaw) * rotX(rj.fraction * pose.headPitch);
            break;
        case Segment::Tail:
            w = pelvis * rotX(rj.fraction * pose.tail);
            break;
        case Segment::UpperArm:
            w = upperArm(rj.index);
            break;
        case Segment::Forearm:
            w = upperArm(rj.index) * rotX(-pose.arms[rj.index].elbow);
            break;
        case Segment::Hand:
            w = upperArm(rj.index) * rotX(-pose.arms[rj.index].elbow)
                * rotX(-pose.arms[rj.index].wrist);
            break;
        case Segment::Thigh: {
            // The shin and the foot joints are the next two joints of the chain.
            const FootTarget& target = pose.feet[rj.index];
            int shinJoint = -1;
            for (int c = j + 1; c < n && shinJoint < 0; ++c)
                if (s.parents[c] == j)
                    shinJoint = c;
            int footJoint = -1;
            for (int c = shinJoint + 1; c < n && footJoint < 0; ++c)
                if (s.parents[c] == shinJoint)
                    footJoint = c;
            const double l1 = s.offsets[shinJoint].norm() * rig.unitToMetres;
            const double l2 = s.offsets[footJoint].norm() * rig.unitToMetres;
            // Front legs of the four-legged rig bend backwards.
            const double sign = rig.layout == "four-legged" && rj.index < 2 ? -1.0 : 1.0;
            const V hinge = rotY(0.5 * (target.yaw + pose.yaw)) * V::UnitX();
            M3 thigh, shin;
            solveLeg(
                position[j] * rig.unitToMetres, target.ankle, l1, l2, hinge, sign, thigh, shin);
            w = thigh;
            shinWorld[rj.index] = shin;
            break;
        }
        case Segment::Shin:
            w = shinWorld[rj.index];
            break;
        case Segment::Foot:
            w = rotY(pose.feet[rj.index].yaw) * rotX(pose.feet[rj.index].pitch);
            break;
        }
        world[j] = rj.segment == Segment::Fixed ? w : M3(w * rj.rest);
        if (s.channels[j].empty())
            continue;
        const M3 local = p < 0 ? world[j] : M3(world[p].transpose() * world[j]);
        const V zyx = zyxDegrees(local);
        float* out = row + s.firstChannel[j];
        int k = 0;
        if (p < 0) {
            for (int a = 0; a < 3; ++a)
                out[k++] = static_cast<float>(position[j][a]);
        }
        for (int a = 0; a < 3; ++a)
            out[k++] = static_cast<float>(zyx[a]);
    }
}

Clip clipFromPoses(
    const Rig& rig, const std::vector<BodyPose>& poses, double fps, const std::string& name)
{
    Clip clip;
    clip.path = name;
    clip.format = ClipFormat::Generated;
    clip.skeleton = rig.skeleton;
    clip.lengthUnitToMetres = rig.unitToMetres;
    clip.motion.frameTime = 1.0 / fps;
    clip.motion.values
        = ChannelMatrix::Zero(static_cast<Eigen::Index>(poses.size()), rig.skeleton.channelCount());
    for (std::size_t f = 0; f < poses.size(); ++f)
        posePose(rig, poses[f], clip.motion.values.row(static_cast<Eigen::Index>(f)).data());
    return clip;
}

namespace {

void checkZyx(const Skeleton& s)
{
    for (int j = 0; j < s.jointCount(); ++j) {
        const auto& c = s.channels[j];
        if (!(c.empty() || c == kZyx || (j == 0 && c == kRootChannels)))
            throw std::invalid_argument("joint " + s.names[j] + ": channels other than Z Y X");
    }
}

// Applies f(joint, local rotation) → new local rotation to every rotating joint.
template <typename F> void mapRotations(Clip& clip, F f)
{
    const Skeleton& s = clip.skeleton;
    for (int r = 0; r < clip.motion.frameCount(); ++r) {
        float* row = clip.motion.values.row(r).data();
        for (int j = 0; j < s.jointCount(); ++j) {
            if (s.channels[j].empty())
                continue;
            float* rot = row + s.firstChannel[j] + (j == 0 ? 3 : 0);
            const V zyx = zyxDegrees(f(j, fromZyxDegrees(rot)));
            for (int a = 0; a < 3; ++a)
                rot[a] = static_cast<float>(zyx[a]);
        }
    }
}

} // namespace

Clip mirroredClip(const Clip& clip)
{
    const Skeleton& s = clip.skeleton;
    checkZyx(s);
    // Partners: the joint whose rest position is this one's mirror image (x → −x).
    std::vector<V> rest(s.jointCount());
    for (int j = 0; j < s.jointCount(); ++j)
        rest[j] = s.parents[j] < 0 ? V(s.offsets[j]) : V(rest[s.parents[j]] + s.offsets[j]);
    std::vector<int> partner(s.jointCount(), -1);
    const double tol = 1e-6 * std::max(1.0, rest.back().norm());
    for (int j = 0; j < s.jointCount(); ++j)
        for (int k = 0; k < s.jointCount() && partner[j] < 0; ++k)
            if ((rest[k] - V(-rest[j].x(), rest[j].y(), rest[j].z())).norm() < tol
                && s.channels[k] == s.channels[j])
                partner[j] = k;
    for (int j = 0; j < s.jointCount(); ++j)
        if (partner[j] < 0)
            throw std::invalid_argument("joint " + s.names[j] + " has no mirror image");
    Clip out = clip;
    // M R M with M = diag(−1, 1, 1): Rz(z) Ry(y) Rx(x) → Rz(−z) Ry(−y) Rx(x).
    for (int r = 0; r < clip.motion.frameCount(); ++r) {
        const float* in = clip.motion.values.row(r).data();
        float* o = out.motion.values.row(r).data();
        for (int j = 0; j < s.jointCount(); ++j) {
            if (s.channels[j].empty())
                continue;
            const float* src = in + s.firstChannel[partner[j]];
            float* dst = o + s.firstChannel[j];
            int k = 0;
            if (j == 0) {
                dst[0] = -src[0];
                dst[1] = src[1];
                dst[2] = src[2];
                k = 3;
            }
            dst[k] = -src[k];
            dst[k + 1] = -src[k + 1];
            dst[k + 2] = src[k + 2];
        }
    }
    return out;
}

Clip zUpClip(const Clip& clip)
{
    checkZyx(clip.skeleton);
    Clip out = clip;
    const M3 r = rotX(kPi / 2); // +Y → +Z
    for (auto& o : out.skeleton.offsets)
        o = r * o;
    mapRotations(out, [&](int, const M3& m) { return M3(r * m * r.transpose()); });
    for (int f = 0; f < out.motion.frameCount(); ++f) {
        float* p = out.motion.values.row(f).data() + out.skeleton.firstChannel[0];
        const V q = r * V(p[0], p[1], p[2]);
        for (int a = 0; a < 3; ++a)
            p[a] = static_cast<float>(q[a]);
    }
    return out;
}

Clip scaledClip(const Clip& clip, double factor)
{
    checkZyx(clip.skeleton);
    Clip out = clip;
    for (auto& o : out.skeleton.offsets)
        o *= factor;
    for (int f = 0; f < out.motion.frameCount(); ++f) {
        float* p = out.motion.values.row(f).data() + out.skeleton.firstChannel[0];
        for (int a = 0; a < 3; ++a)
            p[a] = static_cast<float>(p[a] * factor);
    }
    out.lengthUnitToMetres = clip.lengthUnitToMetres / factor;
    return out;
}

} // namespace keypose::demo
