// Joint roles of the three skeleton patterns of issue 18 that got wrong roles: a Biovision-classic
// arm chain with End Sites only, SMPL names in a Z-up file with its JOINT blocks in an unusual
// order, Kinect v2 names with large offsets not upright along an axis. Each as a small hand-made
// file (tests/data/roles, every role written down as a person would choose it) and as a real CMU
// clip re-exported under the pattern's names at test time (keyposes equal the original's). Then
// the rule itself: names that contradict the shape are warnings naming the joints.
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "skeleton_variants.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <functional>
#include <map>

namespace keypose {
namespace {

using Expected = std::map<Role, std::string>;

std::filesystem::path fixture(const char* name)
{
    return test::testDataDir() / "roles" / name;
}

// Every one of the 16 roles is the expected joint (by name).
void expectRoles(const Skeleton& s, const RoleMap& m, const Expected& want, const std::string& what)
{
    ASSERT_FALSE(m.generic) << what << ": "
                            << (m.warnings.empty() ? "" : m.warnings.back().message);
    ASSERT_EQ(want.size(), size_t(kRoleCount)) << what;
    for (const auto& [role, joint] : want)
        EXPECT_EQ(s.names[m.joints[static_cast<int>(role)]], joint)
            << what << ": " << roleName(role) << " (" << m.scheme << ")";
}

bool hasWarningNaming(
    const Warnings& w, const std::string& code, const std::vector<std::string>& joints)
{
    return std::any_of(w.begin(), w.end(), [&](const Warning& x) {
        if (x.code != code)
            return false;
        for (const std::string& j : joints)
            if (x.message.find("'" + j + "'") == std::string::npos)
                return false;
        return true;
    });
}

std::string listed(const std::vector<int>& v)
{
    std::string s;
    for (int f : v)
        s += std::to_string(f) + " ";
    return s;
}

// The roles as a joint mapping (role name -> joint name), for analyze()'s Params.
std::map<std::string, std::string> asMapping(const Expected& e)
{
    std::map<std::string, std::string> out;
    for (const auto& [role, joint] : e)
        out[std::string(roleName(role))] = joint;
    return out;
}

// ---- Biovision classic: LeftCollar → LeftShoulder → LeftElbow → LeftWrist, End Sites only ----

const Expected kBiovision = { { Role::LShoulder, "LeftShoulder" },
    { Role::RShoulder, "RightShoulder" }, { Role::LElbow, "LeftElbow" },
    { Role::RElbow, "RightElbow" }, { Role::LWrist, "LeftWrist" }, { Role::RWrist, "RightWrist" },
    { Role::LFinger, "LeftWrist_End" }, { Role::RFinger, "RightWrist_End" },
    { Role::LKnee, "LeftKnee" }, { Role::RKnee, "RightKnee" }, { Role::LAnkle, "LeftAnkle" },
    { Role::RAnkle, "RightAnkle" }, { Role::LToe, "LeftAnkle_End" },
    { Role::RToe, "RightAnkle_End" }, { Role::Neck, "Neck" }, { Role::Head, "Head" } };

// The file's forearm (11.3) is longer than its upper arm (10.6): the longest-bone reading puts
// the shoulder at LeftElbow. The names settle it, and say so.
TEST(RolePatterns, BiovisionClassicArmChainFollowsItsNames)
{
    const Clip clip = loadClip(fixture("biovision_classic.bvh").string());
    const RoleMap m = findRoles(clip.skeleton);
    expectRoles(clip.skeleton, m, kBiovision, "biovision");
    EXPECT_EQ(m.scheme, "joint-named");
    EXPECT_TRUE(m.isStandIn(Role::LFinger));
    EXPECT_TRUE(m.isStandIn(Role::RToe));
    EXPECT_TRUE(
        hasWarningNaming(m.warnings, "role-name-override", { "LeftElbow", "LeftShoulder" }));
    EXPECT_TRUE(
        hasWarningNaming(m.warnings, "role-name-override", { "RightWrist_End", "RightWrist" }));
}

// 131_01 (LeftCollar → LeftShoulder → LeftElbow → LeftWrist → lhand → LFingers, LeftToe) as a
// Biovision-classic file: no hip joints, hand or toe joints, End Sites where LFingers and LeftToe
// were (lhand and LHipJoint never rotate and have no length, so every role point stays exact).
Clip biovisionFrom131(const Clip& clip)
{
    const Skeleton& s = clip.skeleton;
    std::vector<bool> drop
        = test::descendantsOf(s, { "LeftWrist", "RightWrist", "LeftAnkle", "RightAnkle" });
    for (const char* n : { "LHipJoint", "RHipJoint" })
        drop[s.find(n)] = true;
    Clip v = test::withoutJoints(clip, drop);
    for (const auto& [end, tip] :
        { std::pair { "LeftWrist", "LFingers" }, { "RightWrist", "RFingers" },
            { "LeftAnkle", "LeftToe" }, { "RightAnkle", "RightToe" } })
        v = test::withEndSite(v, end, test::restOffsetFrom(s, s.find(end), s.find(tip)));
    return v;
}

TEST(RolePatterns, BiovisionClassicReExportOfARealClipKeepsItsKeyposes)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/131_01.bvh", path);
    const Clip original = loadClip(path.string());
    const Clip v = biovisionFrom131(original);
    // 131_01's neck is "lowerneck" (at the chest, below "Neck"), as in the original's roles.
    Expected want = kBiovision;
    want[Role::Neck] = "lowerneck";
    expectRoles(v.skeleton, findRoles(v.skeleton), want, "131_01 as Biovision");
    const Analysis a = analyze(original), b = analyze(v);
    EXPECT_EQ(b.keyposes, a.keyposes) << listed(b.keyposes) << "vs " << listed(a.keyposes);

    // The forearms 1.4× as long (longer than the upper arms, as in the files that failed): the
    // same roles, and the keyposes of the clip with its 16 roles mapped by hand.
    Clip longer = v;
    for (const char* wrist : { "LeftWrist", "RightWrist" })
        longer.skeleton.offsets[longer.skeleton.find(wrist)] *= 1.4;
    const RoleMap m = findRoles(longer.skeleton);
    expectRoles(longer.skeleton, m, want, "131_01 as Biovision, long forearms");
    Params byHand;
    byHand.roleMap = asMapping(want);
    const Analysis mapped = analyze(longer, byHand), automatic = analyze(longer);
    EXPECT_EQ(automatic.keyposes, mapped.keyposes)
        << listed(automatic.keyposes) << "vs " << listed(mapped.keyposes);
}

// ---- SMPL: Pelvis, L_Hip … L_Hand, Z up, JOINT blocks not in the usual order ----

const Expected kSmpl = { { Role::LShoulder, "L_Shoulder" }, { Role::RShoulder, "R_Shoulder" },
    { Role::LElbow, "L_Elbow" }, { Role::RElbow, "R_Elbow" }, { Role::LWrist, "L_Wrist" },
    { Role::RWrist, "R_Wrist" }, { Role::LFinger, "L_Hand" }, { Role::RFinger, "R_Hand" },
    { Role::LKnee, "L_Knee" }, { Role::RKnee, "R_Knee" }, { Role::LAnkle, "L_Ankle" },
    { Role::RAnkle, "R_Ankle" }, { Role::LToe, "L_Foot" }, { Role::RToe, "R_Foot" },
    { Role::Neck, "Neck" }, { Role::Head, "Head" } };

// SMPL's proportions: the right forearm is 0.3 mm longer than the right upper arm (the longest-
// bone reading shifts that arm), L_Hand is the end of the hand and L_Foot the ball of the foot
// (the "prefixed" scheme's wrist and ankle), the spine block comes before the legs, the right
// collar before the neck.
TEST(RolePatterns, SmplZUpInAnUnusualOrderFollowsItsNames)
{
    const Clip clip = loadClip(fixture("smpl_z_up.bvh").string());
    const Skeleton& s = clip.skeleton;
    ASSERT_LT(s.find("Spine1"), s.find("L_Hip")); // the order the fixture is about
    ASSERT_LT(s.find("R_Collar"), s.find("Neck"));
    const RoleMap m = findRoles(s);
    expectRoles(s, m, kSmpl, "smpl");
    EXPECT_EQ(m.scheme, "smpl");
    EXPECT_EQ(m.up.text(), "+Z");
    EXPECT_EQ(s.names[m.pelvis], "Pelvis");
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-override", { "R_Elbow", "R_Shoulder" }));
    EXPECT_FALSE(std::any_of(m.warnings.begin(), m.warnings.end(),
        [](const Warning& w) { return w.code == "role-name-conflict"; }));
}

// A clip's joints in another order: every joint's children reversed (the legs after the spine,
// the right limb before the left), motion columns moved with them. World positions unchanged.
Clip childrenReversed(const Clip& clip)
{
    const Skeleton& s = clip.skeleton;
    std::vector<std::vector<int>> children(s.jointCount());
    for (int j = 0; j < s.jointCount(); ++j)
        if (s.parents[j] >= 0)
            children[s.parents[j]].insert(children[s.parents[j]].begin(), j);
    Clip out = clip;
    out.skeleton = Skeleton {};
    std::vector<int> newIndex(s.jointCount(), -1), columns;
    std::vector<int> stack = { 0 };
    while (!stack.empty()) {
        const int j = stack.back();
        stack.pop_back();
        newIndex[j]
            = out.skeleton.addJoint(s.names[j], s.parents[j] >= 0 ? newIndex[s.parents[j]] : -1,
                s.offsets[j], s.channels[j], s.endSite[j]);
        out.skeleton.axes.back() = s.axes[j];
        for (size_t c = 0; c < s.channels[j].size(); ++c)
            columns.push_back(s.firstChannel[j] + static_cast<int>(c));
        for (auto it = children[j].rbegin(); it != children[j].rend(); ++it)
            stack.push_back(*it);
    }
    out.motion.values.resize(clip.motion.frameCount(), static_cast<Eigen::Index>(columns.size()));
    for (size_t c = 0; c < columns.size(); ++c)
        out.motion.values.col(static_cast<Eigen::Index>(c)) = clip.motion.values.col(columns[c]);
    return out;
}

// 05_20 (cgspeed MotionBuilder names) re-exported as SMPL: LeftArm → L_Shoulder, LeftHand →
// L_Wrist, LeftHandIndex1 → L_Hand, LeftToeBase → L_Foot …; joints SMPL has no name for keep
// theirs; LHipJoint (no length, never rotates) dropped.
Clip smplFrom0520(const Clip& clip)
{
    static const std::map<std::string, std::string> kNames
        = { { "Hips", "Pelvis" }, { "LowerBack", "Spine1" }, { "Spine", "Spine2" },
              { "Spine1", "Spine3" }, { "Neck", "Neck" }, { "Head", "Head" }, { "UpLeg", "Hip" },
              { "Leg", "Knee" }, { "Foot", "Ankle" }, { "ToeBase", "Foot" },
              { "Shoulder", "Collar" }, { "Arm", "Shoulder" }, { "ForeArm", "Elbow" },
              { "Hand", "Wrist" }, { "FingerBase", "FingerBase" }, { "HandIndex1", "Hand" } };
    std::vector<bool> drop(clip.skeleton.jointCount(), false);
    for (const char* n : { "LHipJoint", "RHipJoint" })
        drop[clip.skeleton.find(n)] = true;
    const std::function<std::string(const std::string&)> rename = [&](const std::string& n) {
        if (n.ends_with("_End")) // as a reader names the End Site of the renamed joint
            return rename(n.substr(0, n.size() - 4)) + "_End";
        for (const char* side : { "Left", "Right" })
            if (n.rfind(side, 0) == 0)
                if (auto it = kNames.find(n.substr(std::string(side).size())); it != kNames.end())
                    return std::string(1, side[0]) + "_" + it->second;
        if (auto it = kNames.find(n); it != kNames.end())
            return it->second;
        return n; // Neck1, LThumb
    };
    return test::renamed(
        test::withoutJoints(clip, drop), [&](const std::string& n, int) { return rename(n); });
}

TEST(RolePatterns, SmplReExportOfARealClipKeepsItsKeyposes)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", path);
    const Clip original = loadClip(path.string());
    const Clip v = childrenReversed(test::rotatedToZUp(smplFrom0520(original)));
    ASSERT_LT(v.skeleton.find("Spine1"), v.skeleton.find("L_Hip"));
    // The helpers keep every world position (turned to Z up): the head's, for one.
    const Pose a = poseAt(original, 50), b = poseAt(v, 50);
    const Eigen::Vector3d h = a.positions[original.skeleton.find("Head")];
    ASSERT_LT((b.positions[v.skeleton.find("Head")] - Eigen::Vector3d(h.x(), -h.z(), h.y())).norm(),
        1e-3);
    const RoleMap m = findRoles(v.skeleton);
    expectRoles(v.skeleton, m, kSmpl, "05_20 as SMPL");
    EXPECT_EQ(m.up.text(), "+Z");
    const Analysis x = analyze(original), y = analyze(v);
    EXPECT_EQ(y.keyposes, x.keyposes) << listed(y.keyposes) << "vs " << listed(x.keyposes);
}

// ---- Kinect v2: SpineBase … HandTipLeft, ThumbLeft, millimetres, tilted ----

const Expected kKinect = { { Role::LShoulder, "ShoulderLeft" },
    { Role::RShoulder, "ShoulderRight" }, { Role::LElbow, "ElbowLeft" },
    { Role::RElbow, "ElbowRight" }, { Role::LWrist, "WristLeft" }, { Role::RWrist, "WristRight" },
    { Role::LFinger, "HandLeft" }, { Role::RFinger, "HandRight" }, { Role::LKnee, "KneeLeft" },
    { Role::RKnee, "KneeRight" }, { Role::LAnkle, "AnkleLeft" }, { Role::RAnkle, "AnkleRight" },
    { Role::LToe, "FootLeft" }, { Role::RToe, "FootRight" }, { Role::Neck, "Neck" },
    { Role::Head, "Head" } };

// Offsets in millimetres, the body turned 20° about X and 35° about Y (a camera's frame). Rooted
// at SpineBase, and at SpineMid (the hips then hang below the root: no joint below the root splits
// into legs and a spine, and the file used to open in generic mode).
TEST(RolePatterns, KinectV2TiltedInMillimetresIsAPerson)
{
    for (const char* file : { "kinect_v2.bvh", "kinect_v2_spinemid_root.bvh" }) {
        const Clip clip = loadClip(fixture(file).string());
        const RoleMap m = findRoles(clip.skeleton);
        expectRoles(clip.skeleton, m, kKinect, file);
        EXPECT_EQ(m.scheme, "kinect-v2") << file;
        EXPECT_EQ(clip.skeleton.names[m.pelvis], "SpineBase") << file;
        EXPECT_FALSE(std::any_of(m.warnings.begin(), m.warnings.end(),
            [](const Warning& w) { return w.code == "generic-skeleton"; }));
        EXPECT_FALSE(analyze(clip).roles.generic) << file;
    }
}

TEST(RolePatterns, KinectV2NamesMapAFlatHierarchy)
{
    // Every joint a child of SpineBase: the structure says nothing, the names say everything.
    Skeleton s;
    s.addJoint("SpineBase", -1, Eigen::Vector3d::Zero(), {});
    for (const char* n : { "SpineMid", "SpineShoulder", "Neck", "Head" })
        s.addJoint(n, 0, Eigen::Vector3d::Zero(), {});
    for (const char* side : { "Left", "Right" })
        for (const char* part : { "Hip", "Knee", "Ankle", "Foot", "Shoulder", "Elbow", "Wrist",
                 "Hand", "HandTip", "Thumb" })
            s.addJoint(std::string(part) + side, 0, Eigen::Vector3d::Zero(), {});
    const RoleMap m = findRoles(s);
    expectRoles(s, m, kKinect, "flat Kinect v2");
    EXPECT_EQ(m.scheme, "kinect-v2");
    EXPECT_EQ(s.names[m.pelvis], "SpineBase");
}

// World positions turned by Q: offsets and root positions by Q, every local rotation conjugated
// (Q R Qᵀ, re-read as the joint's own three Euler channels). Joints need 3 rotation channels.
Clip rotatedBy(Clip clip, const Eigen::Matrix3d& q)
{
    Skeleton& s = clip.skeleton;
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    for (int j = 0; j < s.jointCount(); ++j) {
        s.offsets[j] = q * s.offsets[j];
        std::vector<int> rot, pos;
        for (size_t c = 0; c < s.channels[j].size(); ++c)
            (isRotation(s.channels[j][c]) ? rot : pos).push_back(static_cast<int>(c));
        for (int f = 0; f < clip.motion.frameCount(); ++f) {
            auto value
                = [&](int c) -> float& { return clip.motion.values(f, s.firstChannel[j] + c); };
            if (pos.size() == 3) {
                Eigen::Vector3d p;
                for (int k = 0; k < 3; ++k)
                    p[axisOf(s.channels[j][pos[k]])] = value(pos[k]);
                p = q * p;
                for (int k = 0; k < 3; ++k)
                    value(pos[k]) = static_cast<float>(p[axisOf(s.channels[j][pos[k]])]);
            }
            if (rot.size() != 3)
                continue;
            Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
            for (int c : rot)
                r = r
                    * Eigen::AngleAxisd(
                        value(c) / kDeg, Eigen::Vector3d::Unit(axisOf(s.channels[j][c])))
                          .toRotationMatrix();
            const Eigen::Vector3d e
                = (q * r * q.transpose())
                      .eulerAngles(axisOf(s.channels[j][rot[0]]), axisOf(s.channels[j][rot[1]]),
                          axisOf(s.channels[j][rot[2]]));
            for (int k = 0; k < 3; ++k)
                value(rot[k]) = static_cast<float>(e[k] * kDeg);
        }
    }
    return clip;
}

// The clip re-rooted at `newRoot`, a joint below the root (Kinect's SpineMid): the joints from it
// up to the old root hang the other way round. A BVH joint turns the bones below it, so each
// reversed bone starts with a joint of no length ("<name>_turn") turning the frame back by the
// local rotation of the joint it passes (Lᵀ): every original joint keeps its world position and
// rotation, up to the float channels.
Clip rerootedAt(const Clip& clip, const std::string& newRoot)
{
    const Skeleton& s = clip.skeleton;
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    std::vector<int> path; // old root … new root
    for (int j = s.find(newRoot); j >= 0; j = s.parents[j])
        path.insert(path.begin(), j);
    const int frames = clip.motion.frameCount();
    std::vector<Pose> poses;
    for (int f = 0; f < frames; ++f)
        poses.push_back(poseAt(clip, f));
    auto local = [&](int j, int f) {
        return Eigen::Matrix3d(
            poses[f].rotations[s.parents[j]].transpose() * poses[f].rotations[j]);
    };
    Clip out = clip;
    out.skeleton = Skeleton {};
    std::vector<std::vector<float>> columns;
    auto addEuler = [&](const std::function<Eigen::Matrix3d(int)>& rotation) {
        std::array<std::vector<float>, 3> c;
        for (int f = 0; f < frames; ++f) {
            const Eigen::Vector3d e = rotation(f).eulerAngles(2, 0, 1); // Z X Y, as the channels
            for (int k = 0; k < 3; ++k)
                c[k].push_back(static_cast<float>(e[k] * kDeg));
        }
        for (auto& col : c)
            columns.push_back(std::move(col));
    };
    const std::vector<Channel> zxy = { Channel::Zrotation, Channel::Xrotation, Channel::Yrotation };
    std::function<void(int, int)> copySubtree = [&](int j, int parent) {
        const int k
            = out.skeleton.addJoint(s.names[j], parent, s.offsets[j], s.channels[j], s.endSite[j]);
        for (size_t c = 0; c < s.channels[j].size(); ++c) {
            columns.emplace_back();
            for (int f = 0; f < frames; ++f)
                columns.back().push_back(
                    clip.motion.values(f, s.firstChannel[j] + static_cast<int>(c)));
        }
        for (int c = j + 1; c < s.jointCount(); ++c)
            if (s.parents[c] == j && std::find(path.begin(), path.end(), c) == path.end())
                copySubtree(c, k);
    };
    const int top = path.back();
    int prev = out.skeleton.addJoint(s.names[top], -1, Eigen::Vector3d::Zero(),
        { Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation,
            Channel::Xrotation, Channel::Yrotation });
    for (int k = 0; k < 3; ++k) {
        columns.emplace_back();
        for (int f = 0; f < frames; ++f)
            columns.back().push_back(static_cast<float>(poses[f].positions[top][k]));
    }
    addEuler([&](int f) { return poses[f].rotations[top]; });
    for (int c = top + 1; c < s.jointCount(); ++c)
        if (s.parents[c] == top)
            copySubtree(c, prev);
    for (int i = static_cast<int>(path.size()) - 2; i >= 0; --i) {
        const int j = path[i], below = path[i + 1];
        const int turn
            = out.skeleton.addJoint(s.names[below] + "_turn", prev, Eigen::Vector3d::Zero(), zxy);
        addEuler([&](int f) { return Eigen::Matrix3d(local(below, f).transpose()); });
        prev = out.skeleton.addJoint(s.names[j], turn, -s.offsets[below], {});
        for (int c = j + 1; c < s.jointCount(); ++c)
            if (s.parents[c] == j && std::find(path.begin(), path.end(), c) == path.end())
                copySubtree(c, prev);
    }
    out.motion.values.resize(frames, static_cast<Eigen::Index>(columns.size()));
    for (size_t c = 0; c < columns.size(); ++c)
        for (int f = 0; f < frames; ++f)
            out.motion.values(f, static_cast<Eigen::Index>(c)) = columns[c][f];
    return out;
}

// 05_20 re-exported as Kinect v2: LeftArm → ShoulderLeft, LeftHand → WristLeft, LeftFingerBase
// (on top of the wrist) → HandLeft, LeftHandIndex1 → HandTipLeft, LeftToeBase → FootLeft …;
// LHipJoint and LeftShoulder (no length, never rotate) dropped; LowerBack and Neck1 keep theirs.
Clip kinectFrom0520(const Clip& clip)
{
    static const std::map<std::string, std::string> kNames = { { "Hips", "SpineBase" },
        { "Spine", "SpineMid" }, { "Spine1", "SpineShoulder" }, { "Neck", "Neck" },
        { "Head", "Head" }, { "UpLeg", "Hip" }, { "Leg", "Knee" }, { "Foot", "Ankle" },
        { "ToeBase", "Foot" }, { "Arm", "Shoulder" }, { "ForeArm", "Elbow" }, { "Hand", "Wrist" },
        { "FingerBase", "Hand" }, { "HandIndex1", "HandTip" } };
    std::vector<bool> drop(clip.skeleton.jointCount(), false);
    for (const char* n : { "LHipJoint", "RHipJoint", "LeftShoulder", "RightShoulder" })
        drop[clip.skeleton.find(n)] = true;
    const std::function<std::string(const std::string&)> rename = [&](const std::string& n) {
        if (n.ends_with("_End"))
            return rename(n.substr(0, n.size() - 4)) + "_End";
        if (n == "LThumb" || n == "RThumb")
            return std::string("Thumb") + (n[0] == 'L' ? "Left" : "Right");
        for (const char* side : { "Left", "Right" })
            if (n.rfind(side, 0) == 0)
                if (auto it = kNames.find(n.substr(std::string(side).size())); it != kNames.end())
                    return it->second + side;
        if (auto it = kNames.find(n); it != kNames.end())
            return it->second;
        return n;
    };
    return test::renamed(
        test::withoutJoints(clip, drop), [&](const std::string& n, int) { return rename(n); });
}

TEST(RolePatterns, KinectV2ReExportOfARealClipKeepsItsKeyposes)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", path);
    const Clip original = loadClip(path.string());
    for (const char* n : { "LHipJoint", "LeftShoulder" }) // what kinectFrom0520 relies on
        ASSERT_EQ(
            original.motion.values.col(original.skeleton.firstChannel[original.skeleton.find(n)])
                .cwiseAbs()
                .maxCoeff(),
            0.0f)
            << n;
    const Eigen::Matrix3d q
        = (Eigen::AngleAxisd(35.0 / 180.0 * 3.14159265358979323846, Eigen::Vector3d::UnitY())
            * Eigen::AngleAxisd(20.0 / 180.0 * 3.14159265358979323846, Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
    // CMU units (inches / 0.45) to millimetres.
    const Clip v = rotatedBy(test::scaled(kinectFrom0520(original), 25.4 / 0.45), q);
    const Pose a = poseAt(original, 50), b = poseAt(v, 50);
    ASSERT_LT((b.positions[v.skeleton.find("Head")]
                  - q * (25.4 / 0.45) * a.positions[original.skeleton.find("Head")])
                  .norm(),
        0.5); // mm
    ASSERT_LT((b.positions[v.skeleton.find("HandTipLeft")]
                  - q * (25.4 / 0.45) * a.positions[original.skeleton.find("LeftHandIndex1")])
                  .norm(),
        0.5);
    // HandLeft is on top of the wrist here (cgspeed's FingerBase): the next joint is the finger.
    Expected want = kKinect;
    want[Role::LFinger] = "HandTipLeft";
    want[Role::RFinger] = "HandTipRight";
    expectRoles(v.skeleton, findRoles(v.skeleton), want, "05_20 as Kinect v2");
    const Analysis x = analyze(original), y = analyze(v);
    EXPECT_EQ(y.keyposes, x.keyposes) << listed(y.keyposes) << "vs " << listed(x.keyposes);

    // Rooted at SpineMid, in millimetres: the hierarchy does not read as a body from the root
    // down; the names map it, with SpineBase's frame for the pose.
    const Clip mid = rerootedAt(test::scaled(kinectFrom0520(original), 25.4 / 0.45), "SpineMid");
    ASSERT_EQ(mid.skeleton.parents[0], -1);
    ASSERT_EQ(mid.skeleton.names[0], "SpineMid");
    const Pose c = poseAt(mid, 50);
    for (const auto& [from, to] :
        { std::pair { "Head", "Head" }, { "LeftHandIndex1", "HandTipLeft" },
            { "RightToeBase", "FootRight" }, { "Hips", "SpineBase" } })
        ASSERT_LT((c.positions[mid.skeleton.find(to)]
                      - (25.4 / 0.45) * a.positions[original.skeleton.find(from)])
                      .norm(),
            0.05)
            << to; // mm
    const RoleMap rm = findRoles(mid.skeleton);
    expectRoles(mid.skeleton, rm, want, "05_20 as Kinect v2 rooted at SpineMid");
    EXPECT_EQ(mid.skeleton.names[rm.pelvis], "SpineBase");
    const Analysis z = analyze(mid);
    EXPECT_EQ(z.keyposes, x.keyposes) << listed(z.keyposes) << "vs " << listed(x.keyposes);
}

// ---- The rule: names that contradict the shape are never taken silently ----

TEST(RoleNamesAgainstShape, ABodyPartNameOnAnotherRoleIsAWarningNamingIt)
{
    // Biovision's left knee and ankle names swapped: the names no longer make a chain, the shape
    // decides, and says that the joint it calls the knee is named an ankle, and the reverse.
    Clip clip = loadClip(fixture("biovision_classic.bvh").string());
    Skeleton& s = clip.skeleton;
    std::swap(s.names[s.find("LeftKnee")], s.names[s.find("LeftAnkle")]);
    const RoleMap m = findRoles(s);
    ASSERT_FALSE(m.generic);
    EXPECT_EQ(s.names[m.joints[static_cast<int>(Role::LKnee)]], "LeftAnkle"); // the shape's knee
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-conflict", { "LeftAnkle" }));
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-conflict", { "LeftKnee" }));
}

TEST(RoleNamesAgainstShape, ALeftRoleOnARightNamedJointIsAWarningNamingIt)
{
    // Kinect's elbow names swapped between the arms: each arm is still named by its other
    // joints, so the left elbow is the joint called ElbowRight — a warning, not silence.
    Clip clip = loadClip(fixture("kinect_v2.bvh").string());
    Skeleton& s = clip.skeleton;
    std::swap(s.names[s.find("ElbowLeft")], s.names[s.find("ElbowRight")]);
    const RoleMap m = findRoles(s);
    ASSERT_FALSE(m.generic);
    EXPECT_EQ(s.names[m.joints[static_cast<int>(Role::LElbow)]], "ElbowRight");
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-conflict", { "ElbowRight" }));
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-conflict", { "ElbowLeft" }));
}

TEST(RoleNamesAgainstShape, AHeadOnASideOrAToeOnTheSpineIsAWarningNamingIt)
{
    // The SMPL scramble as names against a sound shape: the head named a shoulder, the
    // right leg's joints named spine joints.
    Clip clip = loadClip(fixture("biovision_classic.bvh").string());
    Skeleton& s = clip.skeleton;
    s.names[s.find("Head")] = "L_Shoulder";
    s.names[s.find("RightKnee")] = "Spine2";
    s.names[s.find("RightAnkle")] = "Spine3";
    const RoleMap m = findRoles(s);
    ASSERT_FALSE(m.generic);
    EXPECT_EQ(s.names[m.joints[static_cast<int>(Role::Head)]], "L_Shoulder");
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-conflict", { "L_Shoulder" }));
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-conflict", { "Spine2" }));
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-name-conflict", { "Spine3" }));
}

TEST(RoleNamesAgainstShape, AHeadBelowTheHipsIsAWarningNamingIt)
{
    // The chest's third branch hangs down past the hips (an upright body otherwise).
    Skeleton s;
    const int hips = s.addJoint("Hips", -1, { 0, 0, 0 }, {});
    for (double x : { 8.0, -8.0 }) {
        const std::string side = x > 0 ? "Left" : "Right";
        int j = s.addJoint(side + "Hip", hips, { x, -2, 0 }, {});
        j = s.addJoint(side + "Knee", j, { 0, -22, 0 }, {});
        j = s.addJoint(side + "Ankle", j, { 0, -21, 0 }, {});
        s.addJoint(side + "Ankle_End", j, { 0, -3, 6 }, {}, true);
    }
    const int chest = s.addJoint("Chest", hips, { 0, 25, 0 }, {});
    for (double x : { 5.0, -5.0 }) {
        const std::string side = x > 0 ? "Left" : "Right";
        int j = s.addJoint(side + "Shoulder", chest, { x, 3, 0 }, {});
        j = s.addJoint(side + "Elbow", j, { 2.4 * x, 0, 0 }, {});
        j = s.addJoint(side + "Wrist", j, { 2 * x, 0, 0 }, {});
        s.addJoint(side + "Wrist_End", j, { x, 0, 0 }, {}, true);
    }
    const int neck = s.addJoint("Neck", chest, { 0, -30, 0 }, {});
    const int head = s.addJoint("Head", neck, { 0, -10, 0 }, {});
    s.addJoint("Head_End", head, { 0, -5, 0 }, {}, true);
    const RoleMap m = findRoles(s);
    ASSERT_FALSE(m.generic);
    ASSERT_EQ(m.up.text(), "+Y");
    EXPECT_EQ(s.names[m.joints[static_cast<int>(Role::Head)]], "Head");
    EXPECT_TRUE(hasWarningNaming(m.warnings, "role-head-below-hips", { "Head", "Hips" }));
}

TEST(RoleNamesAgainstShape, AgreeingNamesGiveNoWarning)
{
    // The patterns once right: no conflict, no head below the hips.
    for (const char* file : { "biovision_classic.bvh", "smpl_z_up.bvh", "kinect_v2.bvh" }) {
        const RoleMap m = findRoles(loadClip(fixture(file).string()).skeleton);
        EXPECT_FALSE(std::any_of(m.warnings.begin(), m.warnings.end(), [](const Warning& w) {
            return w.code == "role-name-conflict" || w.code == "role-head-below-hips";
        })) << file;
    }
}

} // namespace
} // namespace keypose
