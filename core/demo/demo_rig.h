// The demo library's bodies: skeleton layouts (rigs) posed from one description of a body pose.
//
// A BodyPose says where the pelvis is, how the spine, head and arms bend, and where each ankle
// must be (metres, world frame: Y up, the body faces +Z at yaw 0, its left is +X). A Rig is a
// skeleton whose joints each carry a segment role; posePose() turns a BodyPose into one row of
// channel values for that skeleton: world rotations per segment, legs by analytic two-bone IK
// (so a planted ankle stays exactly where it is put), local rotations encoded as Z Y X angles.
#pragma once

#include "core/model/clip.h"

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace keypose::demo {

struct FootTarget {
    Eigen::Vector3d ankle { 0, 0, 0 }; // metres
    double yaw = 0; // about +Y
    double pitch = 0; // + toe down
};

struct ArmPose {
    double flex = 0; // forward raise of the upper arm (rad)
    double abduct = 0; // sideways raise, away from the body
    double twist = 0; // about the upper arm
    double elbow = 0; // forearm flexion (0 = straight)
    double wrist = 0;
};

struct BodyPose {
    Eigen::Vector3d pelvis { 0, 0, 0 };
    double yaw = 0, pitch = 0, roll = 0; // pelvis: R = Ry(yaw) Rx(pitch) Rz(roll)
    double bend = 0, twist = 0, side = 0; // spine relative to the pelvis, over all spine joints
    double headPitch = 0, headYaw = 0; // neck + head relative to the chest
    std::array<ArmPose, 2> arms {}; // 0 = left, 1 = right
    // Human: 0 = left, 1 = right. Four-legged rig: 0/1 = front left/right, 2/3 = hind left/right.
    std::array<FootTarget, 4> feet {};
    double tail = 0;
};

// Linear mix a + w (b − a) of every value.
BodyPose mix(const BodyPose& a, const BodyPose& b, double w);

enum class Segment : unsigned char {
    Fixed, // turns with its parent (hip joints, clavicles, toes, fingers, end sites)
    Pelvis,
    Spine,
    Neck,
    UpperArm,
    Forearm,
    Hand,
    Thigh,
    Shin,
    Foot,
    Tail,
};

struct RigJoint {
    Segment segment = Segment::Fixed;
    int index = 0; // arm (0 left, 1 right) or foot slot (BodyPose::feet)
    double fraction = 1; // Spine/Neck/Tail: the share of the bend reached at this joint
    // The rest pose's frame relative to the canonical one (arms down, legs down, facing +Z): a
    // T-pose arm has Rz(∓90°), so that the same BodyPose gives the same pose on either rest.
    Eigen::Matrix3d rest = Eigen::Matrix3d::Identity();
};

struct Rig {
    std::string layout; // "cmu", "mixamo", "cmu-asf", "four-legged"
    Skeleton skeleton; // offsets in file units; legs straight down in the rest pose
    std::vector<RigJoint> joints;
    double unitToMetres = 1; // metres per file unit
    double ankleHeight = 0; // metres: the ankle above the ground with the foot flat
    double standingPelvis = 0; // metres: pelvis height standing, knees slightly bent
    double hipHalfWidth = 0; // metres
    double legLength = 0; // metres: hip joint to ankle, straight
};

// A CMU MotionBuilder-named BVH skeleton (31 joints, as makeDemoClip), ASF length units.
Rig cmuRig();
// Mixamo-style names ("mixamorig:LeftArm"), centimetres, T-pose rest.
Rig mixamoRig();
// The CMU ASF layout (root, lhipjoint, lfemur, … lhumerus, lradius, lwrist), the shape loadAsf
// builds, for the ASF/AMC writer.
Rig cmuAsfRig();
// A generic four-legged creature (body, chest, neck, head, tail, four legs), metres.
Rig fourLeggedRig();

// One row of channel values (skeleton.channelCount() floats) for `pose`.
void posePose(const Rig& rig, const BodyPose& pose, float* row);

// The standing pose of a human rig: pelvis at standingPelvis, feet under the hips, arms down.
BodyPose standingPose(const Rig& rig);

// A clip of `rig` over `poses` at `fps`.
Clip clipFromPoses(
    const Rig& rig, const std::vector<BodyPose>& poses, double fps, const std::string& name);

// Copies of a clip, exact: the left–right mirror (left/right joints named by "Left"/"Right",
// "l"/"r" prefixes or "_l"/"_r" suffixes swap channels; needs a symmetric skeleton), the same
// motion in a Z-up frame, and every length × `factor`.
Clip mirroredClip(const Clip& clip);
Clip zUpClip(const Clip& clip);
Clip scaledClip(const Clip& clip, double factor);

} // namespace keypose::demo
