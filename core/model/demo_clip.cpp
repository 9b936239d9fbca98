// The demo walk: a CMU MotionBuilder-named skeleton driven by a procedural gait.
//
// Units and axes: ASF length units (1 unit = 0.056444 m, as CMU MB conversions), Y up, the
// walker faces and travels along +Z, its left side is +X. Rest pose: standing, arms hanging,
// about 29 units (1.65 m) from the soles to the top of the head. The ground is y = 0.
//
// The gait: each leg plants its ankle on the ground for 60 % of a 1.1 s cycle (stance) and
// swings it to the next footprint for 40 % with an ease-in/ease-out profile, so the swing
// foot is at rest relative to the ground at toe-off and heel strike. Legs are solved with
// analytic two-bone IK; the pelvis bobs (lowest in double support), sways over the stance leg
// and twists; the chest counter-twists; arms swing opposite to the legs. Speeds relative to
// the pelvis are therefore lowest in double support, which gives the speed curve its clear
// minima at the heel strikes.
#include "core/model/demo_clip.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace keypose {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFps = 120.0;
constexpr double kCycle = 1.1; // seconds per gait cycle (two steps)
constexpr double kStride = 20.0; // units per cycle (1.13 m): 1.03 m/s
constexpr double kStance = 0.6; // fraction of the cycle a foot is planted
constexpr double kAnkleHeight = 1.1; // ankle above the ground with the foot flat
constexpr double kHipsHeight = 16.2; // mean pelvis height while walking
constexpr double kBob = 0.45; // pelvis vertical amplitude
constexpr double kSway = 0.35; // pelvis lateral amplitude
constexpr double kHipHalfWidth = 1.6;
constexpr double kThigh = 7.6;
constexpr double kShin = 7.4;
constexpr double kFootLift = 1.8; // swing clearance of the ankle

const std::vector<Channel> kRot = { Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };

double deg(double rad)
{
    return rad * 180.0 / kPi;
}

Eigen::Matrix3d rotX(double a)
{
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix();
}
Eigen::Matrix3d rotY(double a)
{
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix();
}
Eigen::Matrix3d rotZ(double a)
{
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix();
}

// BVH "Zrotation Yrotation Xrotation": R = Rz(z) Ry(y) Rx(x). Returns (z, y, x) in radians.
Eigen::Vector3d zyxAngles(const Eigen::Matrix3d& r)
{
    const double y = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
    return { std::atan2(r(1, 0), r(0, 0)), y, std::atan2(r(2, 1), r(2, 2)) };
}

Eigen::Matrix3d fromZyx(double z, double y, double x)
{
    return rotZ(z) * rotY(y) * rotX(x);
}

double smoothStep(double s)
{
    return s * s * (3.0 - 2.0 * s);
}

// Where a leg's ankle is at cycle phase `phase` (0 = heel strike) of the cycle `cycleIndex`.
// Footprints are centred under the hip at mid-stance.
Eigen::Vector3d anklePosition(
    double side, double phase, double heelStrikeTime, double speed, double& pitch)
{
    const double lead = 0.5 * kStance * kStride; // ankle ahead of the pelvis at heel strike
    const double plantZ = speed * heelStrikeTime + lead;
    pitch = 0.0;
    if (phase < kStance)
        return { side * kHipHalfWidth, kAnkleHeight, plantZ };
    const double s = (phase - kStance) / (1.0 - kStance);
    const double z = plantZ + kStride * smoothStep(s);
    // Toe down after push-off, toe up before heel strike.
    // Both profiles start and end with zero velocity, so the speed curve has no kinks.
    pitch = 0.35 * std::sin(2.0 * kPi * s) * std::sin(kPi * s);
    return { side * kHipHalfWidth, kAnkleHeight + kFootLift * std::pow(std::sin(kPi * s), 2), z };
}

struct Columns {
    int hips, lUpLeg, lLeg, lFoot, lToe, rUpLeg, rLeg, rFoot, rToe;
    int lowerBack, spine, spine1, neck, neck1, head;
    int lArm, lForeArm, lHand, rArm, rForeArm, rHand;
};

void setRotation(float* row, int column, const Eigen::Vector3d& zyx)
{
    row[column + 0] = static_cast<float>(deg(zyx[0]));
    row[column + 1] = static_cast<float>(deg(zyx[1]));
    row[column + 2] = static_cast<float>(deg(zyx[2]));
}

// Two-bone IK in world space: hip, ankle target, knee bending forward (+Z). Returns the world
// rotations of thigh and shin whose local -Y axis points along the bone (as in the rest pose).
void solveLeg(const Eigen::Vector3d& hip, const Eigen::Vector3d& ankle, Eigen::Matrix3d& thigh,
    Eigen::Matrix3d& shin)
{
    Eigen::Vector3d d = ankle - hip;
    const double reach = std::min(d.norm(), 0.999 * (kThigh + kShin));
    const Eigen::Vector3d dir = d.normalized();
    // Knee axis: lateral, orthogonal to the hip-ankle line.
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(dir) * dir;
    axis.normalize();
    const double cosA = (kThigh * kThigh + reach * reach - kShin * kShin) / (2.0 * kThigh * reach);
    const double alpha = std::acos(std::clamp(cosA, -1.0, 1.0));
    // Rotating about +X by -alpha turns a downward vector forward (+Z): the knee leads.
    const Eigen::Vector3d thighDir = Eigen::AngleAxisd(-alpha, axis) * dir;
    const Eigen::Vector3d knee = hip + kThigh * thighDir;
    const Eigen::Vector3d shinDir = (hip + reach * dir - knee).normalized();
    auto frame = [&](const Eigen::Vector3d& boneDir) {
        Eigen::Matrix3d m;
        const Eigen::Vector3d y = -boneDir;
        const Eigen::Vector3d x = (axis - axis.dot(y) * y).normalized();
        m.col(0) = x;
        m.col(1) = y;
        m.col(2) = x.cross(y);
        return m;
    };
    thigh = frame(thighDir);
    shin = frame(shinDir);
}

} // namespace

Clip makeDemoClip(double seconds)
{
    Clip clip;
    clip.path = "demo-walk (generated)";
    clip.format = ClipFormat::Generated;
    clip.lengthUnitToMetres = 0.056444;
    clip.firstFrameNumber = 0;

    Skeleton& s = clip.skeleton;
    const std::vector<Channel> rootChannels = { Channel::Xposition, Channel::Yposition,
        Channel::Zposition, Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };
    using V = Eigen::Vector3d;
    Columns c {};
    const int hips = s.addJoint("Hips", -1, V(0, 0, 0), rootChannels);
    c.hips = s.firstChannel[hips];
    auto leg = [&](const char* hipJoint, const char* upLeg, const char* legName, const char* foot,
                   const char* toe, double side, int& cUp, int& cLeg, int& cFoot, int& cToe) {
        const int hj = s.addJoint(hipJoint, hips, V(0, 0, 0), kRot);
        const int up = s.addJoint(upLeg, hj, V(side * kHipHalfWidth, -1.2, 0.0), kRot);
        const int kn = s.addJoint(legName, up, V(0, -kThigh, 0), kRot);
        const int an = s.addJoint(foot, kn, V(0, -kShin, 0), kRot);
        const int to = s.addJoint(toe, an, V(0, -1.0, 2.2), kRot);
        s.addJoint(std::string(toe) + "_End", to, V(0, 0, 1.0), {}, true);
        cUp = s.firstChannel[up];
        cLeg = s.firstChannel[kn];
        cFoot = s.firstChannel[an];
        cToe = s.firstChannel[to];
    };
    leg("LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", 1.0, c.lUpLeg, c.lLeg,
        c.lFoot, c.lToe);
    leg("RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", -1.0, c.rUpLeg, c.rLeg,
        c.rFoot, c.rToe);
    const int lowerBack = s.addJoint("LowerBack", hips, V(0, 0.6, -0.1), kRot);
    const int spine = s.addJoint("Spine", lowerBack, V(0, 2.2, 0), kRot);
    const int spine1 = s.addJoint("Spine1", spine, V(0, 2.2, 0), kRot);
    const int neck = s.addJoint("Neck", spine1, V(0, 2.4, 0.1), kRot);
    const int neck1 = s.addJoint("Neck1", neck, V(0, 1.0, 0.2), kRot);
    const int head = s.addJoint("Head", neck1, V(0, 1.0, 0.1), kRot);
    s.addJoint("Head_End", head, V(0, 2.6, 0.1), {}, true);
    c.lowerBack = s.firstChannel[lowerBack];
    c.spine = s.firstChannel[spine];
    c.spine1 = s.firstChannel[spine1];
    c.neck = s.firstChannel[neck];
    c.neck1 = s.firstChannel[neck1];
    c.head = s.firstChannel[head];
    auto arm = [&](const char* shoulder, const char* armName, const char* foreArm, const char* hand,
                   const char* fingerBase, const char* index, const char* thumb, double side,
                   int& cArm, int& cFore, int& cHand) {
        const int sh = s.addJoint(shoulder, spine1, V(side * 0.4, 2.0, 0.1), kRot);
        const int ar = s.addJoint(armName, sh, V(side * 3.0, 0.1, 0.0), kRot);
        const int fo = s.addJoint(foreArm, ar, V(0, -5.4, 0), kRot);
        const int ha = s.addJoint(hand, fo, V(0, -4.6, 0), kRot);
        const int fb = s.addJoint(fingerBase, ha, V(0, -0.9, 0), kRot);
        const int ix = s.addJoint(index, fb, V(0, -0.7, 0), kRot);
        s.addJoint(std::string(index) + "_End", ix, V(0, -0.6, 0), {}, true);
        const int th = s.addJoint(thumb, ha, V(0, -0.4, 0.5), kRot);
        s.addJoint(std::string(thumb) + "_End", th, V(0, -0.5, 0.5), {}, true);
        cArm = s.firstChannel[ar];
        cFore = s.firstChannel[fo];
        cHand = s.firstChannel[ha];
    };
    arm("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftFingerBase", "LeftHandIndex1",
        "LThumb", 1.0, c.lArm, c.lForeArm, c.lHand);
    arm("RightShoulder", "RightArm", "RightForeArm", "RightHand", "RightFingerBase",
        "RightHandIndex1", "RThumb", -1.0, c.rArm, c.rForeArm, c.rHand);

    const int frames = std::max(1, static_cast<int>(std::lround(seconds * kFps)));
    clip.motion.frameTime = 1.0 / kFps;
    clip.motion.values = ChannelMatrix::Zero(frames, s.channelCount());
    const double speed = kStride / kCycle;

    for (int f = 0; f < frames; ++f) {
        float* row = clip.motion.values.row(f).data();
        const double t = f / kFps;
        // Left heel strikes at phase 0, right half a cycle later.
        const double cycles = t / kCycle;
        const double phaseL = cycles - std::floor(cycles);
        const double cyclesR = cycles - 0.5;
        const double phaseR = cyclesR - std::floor(cyclesR);
        const double strikeL = std::floor(cycles) * kCycle;
        const double strikeR = (std::floor(cyclesR) + 0.5) * kCycle;
        const double w = 2.0 * kPi * phaseL;

        // Pelvis: lowest in double support (phase 0.05 and 0.55), over the stance leg at
        // mid-stance, twisting so the swing-side hip leads.
        const V pelvis(kSway * std::sin(w - 2.0 * kPi * 0.05),
            kHipsHeight - kBob * std::cos(2.0 * (w - 2.0 * kPi * 0.05)), speed * t);
        const double yaw = -0.10 * std::cos(w); // left hip forward at left heel strike
        const double roll = 0.04 * std::sin(2.0 * (w - 2.0 * kPi * 0.05));
        const Eigen::Matrix3d rHips = fromZyx(roll, yaw, 0.0);
        row[c.hips + 0] = static_cast<float>(pelvis.x());
        row[c.hips + 1] = static_cast<float>(pelvis.y());
        row[c.hips + 2] = static_cast<float>(pelvis.z());
        setRotation(row, c.hips + 3, V(roll, yaw, 0.0));

        auto driveLeg
            = [&](double side, double phase, double strike, int cUp, int cLeg, int cFoot) {
                  const V hip = pelvis + rHips * V(side * kHipHalfWidth, -1.2, 0.0);
                  double pitch = 0.0;
                  const V ankle = anklePosition(side, phase, strike, speed, pitch);
                  Eigen::Matrix3d thigh, shin;
                  solveLeg(hip, ankle, thigh, shin);
                  // Flat foot in stance, pitched in swing; forward = +Z.
                  const Eigen::Matrix3d foot = rotX(pitch);
                  setRotation(row, cUp, zyxAngles(rHips.transpose() * thigh));
                  setRotation(row, cLeg, zyxAngles(thigh.transpose() * shin));
                  setRotation(row, cFoot, zyxAngles(shin.transpose() * foot));
              };
        driveLeg(1.0, phaseL, strikeL, c.lUpLeg, c.lLeg, c.lFoot);
        driveLeg(-1.0, phaseR, strikeR, c.rUpLeg, c.rLeg, c.rFoot);

        // Torso: counter-twist against the pelvis, slight forward lean; head steadied.
        setRotation(row, c.lowerBack, V(-0.5 * roll, -0.6 * yaw, 0.05));
        setRotation(row, c.spine, V(-0.3 * roll, -0.5 * yaw, 0.02));
        setRotation(row, c.spine1, V(0.0, -0.3 * yaw, 0.0));
        setRotation(row, c.neck, V(0.0, 0.2 * yaw, -0.04));
        setRotation(row, c.neck1, V(0.0, 0.1 * yaw, 0.0));
        setRotation(row, c.head, V(0.0, 0.1 * yaw, -0.03));

        // Arms: the left arm swings forward (negative X rotation) with the right leg.
        const double swing = 0.35 * std::cos(w); // + when the left leg is forward
        auto driveArm = [&](double side, double armSwing, int cArm, int cFore, int cHand) {
            // Slight abduction keeps the hands off the thighs.
            setRotation(row, cArm, V(side * 0.12, 0.0, armSwing));
            // The elbow flexes more when the arm is ahead.
            setRotation(row, cFore, V(0.0, 0.0, -0.25 - 0.35 * std::max(0.0, -armSwing)));
            setRotation(row, cHand, V(0.0, 0.0, -0.1));
        };
        driveArm(1.0, swing, c.lArm, c.lForeArm, c.lHand);
        driveArm(-1.0, -swing, c.rArm, c.rForeArm, c.rHand);
    }
    return clip;
}

} // namespace keypose
