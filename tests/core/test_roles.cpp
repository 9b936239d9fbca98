// Joint roles: side tokens of every convention, the structure of every shared clip and of the
// wild BVH files (expected joints written down from reading the files), stand-ins, the generic
// mode, overrides and the mapping file.
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "core/kinematics/upright.h"
#include "test_support.h"

#include <filesystem>
#include <fstream>
#include <set>

namespace keypose {
namespace {

// A flat skeleton with the given joint names: no structure, only names.
Skeleton skeletonNamed(const std::vector<std::string>& names)
{
    Skeleton s;
    for (size_t i = 0; i < names.size(); ++i)
        s.addJoint(names[i], i == 0 ? -1 : 0, Eigen::Vector3d::Zero(), {});
    return s;
}

std::string jointOf(const Skeleton& s, const RoleMap& m, Role r)
{
    return s.names[m.joints[static_cast<int>(r)]];
}

bool hasWarning(const Warnings& w, const std::string& code)
{
    return std::any_of(w.begin(), w.end(), [&](const Warning& x) { return x.code == code; });
}

std::filesystem::path wildDir()
{
    if (const char* env = std::getenv("KEYPOSE_WILD_DIR"); env && *env)
        return env;
    return test::mocapDir() / ".." / "mocap-wild";
}

// `var` = ../shared/mocap-wild/<name>; skipped locally, failed under CI=true when missing.
#define KEYPOSE_REQUIRE_WILD(name, var)                                                \
    const std::filesystem::path var = wildDir() / (name);                              \
    if (!std::filesystem::exists(var)) {                                               \
        if (test::inCi())                                                              \
            FAIL() << "missing " << var << " (CI=true: the data folder is required)";  \
        GTEST_SKIP() << "missing " << var;                                             \
    }

TEST(SideTokens, EveryConvention)
{
    for (const char* left : {"LeftArm", "ShoulderLeft", "left_hip", "lShldr", "LHipJoint", "L_Hip",
                             "hand_l", "Bip01 L Thigh", "hand.L", "ArmL", "mixamorig:LeftHand",
                             "lhumerus", "l_calf", "LEFT_FOOT", "Armature|upperarm.l"})
        EXPECT_EQ(sideOfName(left), Side::Left) << left;
    for (const char* right : {"RightArm", "ShoulderRight", "right_knee", "rShldr", "RHipJoint",
                              "R_Ankle", "foot_r", "Bip01 R Calf", "hand.R", "HandR", "rfemur"})
        EXPECT_EQ(sideOfName(right), Side::Right) << right;
    for (const char* centre : {"Hips", "lowerback", "LowerBack", "LOWERBACK", "Root", "Ribs",
                               "Neck", "head", "Spine1", "joint_Root", "RL"})
        EXPECT_EQ(sideOfName(centre), Side::None) << centre;
}

TEST(JointRoles, FlatSkeletonStillMapsByWholeSchemes)
{
    // No structure to read: a scheme that names every role maps it (the Mixamo prefix is cut).
    const Skeleton s = skeletonNamed(
        {"mixamorig:Hips", "mixamorig:Neck", "mixamorig:Head", "mixamorig:LeftShoulder",
         "mixamorig:LeftArm", "mixamorig:LeftForeArm", "mixamorig:LeftHand",
         "mixamorig:LeftHandIndex1", "mixamorig:RightShoulder", "mixamorig:RightArm",
         "mixamorig:RightForeArm", "mixamorig:RightHand", "mixamorig:RightHandIndex1",
         "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot", "mixamorig:LeftToeBase",
         "mixamorig:RightUpLeg", "mixamorig:RightLeg", "mixamorig:RightFoot",
         "mixamorig:RightToeBase"});
    const RoleMap m = findRoles(s);
    EXPECT_FALSE(m.generic);
    EXPECT_EQ(m.scheme, "cmu-cgspeed-mb");
    EXPECT_EQ(jointOf(s, m, Role::LShoulder), "mixamorig:LeftArm");
    EXPECT_EQ(jointOf(s, m, Role::LToe), "mixamorig:LeftToeBase");

    const Skeleton unreal = skeletonNamed(
        {"root", "pelvis", "upperarm_l", "lowerarm_l", "hand_l", "index_01_l", "upperarm_r",
         "lowerarm_r", "hand_r", "index_01_r", "calf_l", "foot_l", "ball_l", "calf_r", "foot_r",
         "ball_r", "neck_01", "head"});
    const RoleMap um = findRoles(unreal);
    EXPECT_EQ(um.scheme, "unreal");
    EXPECT_EQ(unreal.names[um.pelvis], "pelvis");
}

TEST(JointRoles, NoBodyAndNoNamesIsGenericNotAnError)
{
    const Skeleton s = skeletonNamed({"Hips", "LeftArm", "LeftForeArm", "LeftHand", "Neck", "Head"});
    const RoleMap m = findRoles(s);
    EXPECT_TRUE(m.generic);
    EXPECT_EQ(m.featureJoints.size(), 5u);  // every joint but the root
    EXPECT_TRUE(hasWarning(m.warnings, "generic-skeleton"));
}

// A four-legged animal: hips with two hind legs and a tail, a horizontal spine to a chest with
// two front legs and a neck. The same branching as a person, but the spine does not rise.
TEST(JointRoles, AQuadrupedIsNotTakenForAPerson)
{
    Skeleton s;
    const int hips = s.addJoint("a", -1, {0, 60, 0}, {});
    auto leg = [&](int from, double x) {
        int j = s.addJoint("b", from, {x, -5, 0}, {});
        j = s.addJoint("c", j, {0, -25, 0}, {});
        j = s.addJoint("d", j, {0, -25, 0}, {});
        s.addJoint("e", j, {0, -5, 5}, {}, true);
    };
    leg(hips, 10);
    leg(hips, -10);
    s.addJoint("tail", hips, {0, 5, -30}, {});
    const int spine = s.addJoint("f", hips, {0, 0, 40}, {});
    const int chest = s.addJoint("g", spine, {0, 0, 30}, {});
    leg(chest, 10);
    leg(chest, -10);
    const int neck = s.addJoint("h", chest, {0, 15, 15}, {});
    s.addJoint("i", neck, {0, 5, 20}, {});
    const RoleMap m = findRoles(s);
    EXPECT_TRUE(m.generic);
    ASSERT_TRUE(hasWarning(m.warnings, "generic-skeleton"));
    EXPECT_NE(m.warnings.back().message.find("spine"), std::string::npos) << m.warnings.back().message;
}

TEST(JointRoles, OverridesWinAndNameTheirSource)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", path);
    const Clip clip = loadClip(path.string());
    const RoleMap m = findRoles(clip.skeleton, {{"Head", "Neck1"}, {"Pelvis", "LowerBack"}});
    EXPECT_EQ(jointOf(clip.skeleton, m, Role::Head), "Neck1");
    EXPECT_EQ(m.source[static_cast<int>(Role::Head)], RoleSource::User);
    EXPECT_EQ(clip.skeleton.names[m.pelvis], "LowerBack");
    EXPECT_TRUE(hasWarning(m.warnings, "role-mapping"));
    EXPECT_THROW(findRoles(clip.skeleton, {{"RToe", "NoSuchJoint"}}), AnalysisError);
    EXPECT_THROW(findRoles(clip.skeleton, {{"Tail", "Hips"}}), AnalysisError);
}

TEST(JointRoles, AUserMappingOfAll16MakesAGenericSkeletonHuman)
{
    const Skeleton s = skeletonNamed({"a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l",
                                      "m", "n", "o", "p", "q"});
    std::map<std::string, std::string> mapping;
    for (int r = 0; r < kRoleCount; ++r)
        mapping[std::string(roleName(static_cast<Role>(r)))] = s.names[r + 1];
    const RoleMap m = findRoles(s, mapping);
    EXPECT_FALSE(m.generic);
    EXPECT_EQ(m.scheme, "user mapping");
    EXPECT_EQ(jointOf(s, m, Role::Head), "q");
    // Half a mapping leaves it generic and says why.
    mapping.erase("Head");
    EXPECT_TRUE(hasWarning(findRoles(s, mapping).warnings, "role-mapping-unused"));
}

TEST(JointRoles, MappingFileErrorsCarryTheLine)
{
    const auto path = std::filesystem::temp_directory_path() / "keypose_roles_test.map";
    {
        std::ofstream out(path);
        out << "# mapping\nLFinger = LeftHand_End\n\nPelvis=Hips  # root\nElbowish = X\n";
    }
    try {
        loadRoleMapping(path.string());
        FAIL() << "expected ParseError";
    } catch (const ParseError& e) {
        EXPECT_EQ(e.line(), 5);
        EXPECT_NE(std::string(e.what()).find("expected a role name"), std::string::npos);
    }
    {
        std::ofstream out(path);
        out << "LFinger = LeftHand_End\nPelvis=Hips  # root\n";
    }
    const auto map = loadRoleMapping(path.string());
    EXPECT_EQ(map.at("LFinger"), "LeftHand_End");
    EXPECT_EQ(map.at("Pelvis"), "Hips");
    std::filesystem::remove(path);
}

// The roles make a body: each limb a chain of ancestors, the two sides sharing no joint.
void expectBodyShape(const Skeleton& s, const RoleMap& m)
{
    auto j = [&](Role r) { return m.joints[static_cast<int>(r)]; };
    auto chain = [&](std::vector<Role> roles, bool lastMayRepeat) {
        for (size_t i = 1; i < roles.size(); ++i) {
            const bool same = j(roles[i]) == j(roles[i - 1]);
            EXPECT_TRUE(isAncestorOrSelf(s, j(roles[i - 1]), j(roles[i])) &&
                        (!same || (lastMayRepeat && i + 1 == roles.size())))
                << roleName(roles[i - 1]) << " above " << roleName(roles[i]);
        }
    };
    chain({Role::LShoulder, Role::LElbow, Role::LWrist, Role::LFinger}, true);
    chain({Role::RShoulder, Role::RElbow, Role::RWrist, Role::RFinger}, true);
    chain({Role::LKnee, Role::LAnkle, Role::LToe}, true);
    chain({Role::RKnee, Role::RAnkle, Role::RToe}, true);
    chain({Role::Neck, Role::Head}, false);
    std::set<int> left, right;
    for (int r = 0; r < 14; ++r)
        (r % 2 == 0 ? left : right).insert(m.joints[r]);
    for (int l : left)
        EXPECT_FALSE(right.count(l)) << s.names[l] << " on both sides";
}

struct RealClipScheme {
    const char* file;
    const char* scheme;
};

class RealClipRoles : public ::testing::TestWithParam<RealClipScheme> {};

TEST_P(RealClipRoles, SchemeIsRecognisedInsideTheStructure)
{
    KEYPOSE_REQUIRE_MOCAP(GetParam().file, path);
    const Clip clip = loadClip(path.string());
    const RoleMap m = findRoles(clip.skeleton);
    EXPECT_EQ(m.scheme, GetParam().scheme);
    EXPECT_FALSE(m.generic);
    std::set<int> distinct(m.joints.begin(), m.joints.end());
    EXPECT_EQ(distinct.size(), 16u);
    expectBodyShape(clip.skeleton, m);
}

INSTANTIATE_TEST_SUITE_P(
    SharedClips, RealClipRoles,
    ::testing::Values(RealClipScheme{"bvh/07_01.bvh", "cmu-cgspeed-daz"},
                      RealClipScheme{"bvh/05_20.bvh", "cmu-cgspeed-mb"},
                      RealClipScheme{"bvh/131_01.bvh", "joint-named"},
                      RealClipScheme{"bvh/94_01.bvh", "joint-named"},
                      RealClipScheme{"asf-amc/07_02.amc", "cmu-asf"},
                      RealClipScheme{"bvh-other/bandainamco_dataset-1_walk_normal_001.bvh",
                                     "bandai-namco"}),
    [](const auto& info) { return test::testName(info.param.file); });

// Human files of ../shared/mocap-wild: the joints read off each file by hand (role order
// LShoulder RShoulder LElbow RElbow LWrist RWrist LFinger RFinger LKnee RKnee LAnkle RAnkle
// LToe RToe Neck Head), the up axis of its rest pose, and whether fingers/toes are stand-ins.
struct WildHuman {
    const char* file;
    std::array<const char*, kRoleCount> joints;
    const char* up;
    bool fingerStandIn, toeStandIn;
};

class WildHumanRoles : public ::testing::TestWithParam<WildHuman> {};

TEST_P(WildHumanRoles, RolesComeFromTheStructure)
{
    const WildHuman& w = GetParam();
    KEYPOSE_REQUIRE_WILD(w.file, path);
    const Clip clip = loadClip(path.string());
    const RoleMap m = findRoles(clip.skeleton);
    ASSERT_FALSE(m.generic) << m.warnings.back().message;
    for (int r = 0; r < kRoleCount; ++r)
        EXPECT_EQ(jointOf(clip.skeleton, m, static_cast<Role>(r)), w.joints[r])
            << roleName(static_cast<Role>(r));
    EXPECT_EQ(m.up.text(), w.up);
    EXPECT_TRUE(m.up.detected);
    EXPECT_EQ(m.isStandIn(Role::LFinger), w.fingerStandIn);
    EXPECT_EQ(m.isStandIn(Role::RToe), w.toeStandIn);
    expectBodyShape(clip.skeleton, m);
    // Stood upright for drawing, it is a Y-up skeleton with the same roles.
    const RoleMap upright = findRoles(uprightClip(clip, m.up).skeleton);
    EXPECT_EQ(upright.up.text(), "+Y");
    EXPECT_EQ(upright.joints, m.joints);
    // Every stand-in is a warning naming the joint used.
    for (int r = 0; r < kRoleCount; ++r)
        if (m.source[r] == RoleSource::StandIn) {
            const std::string joint = clip.skeleton.names[m.joints[r]];
            EXPECT_TRUE(std::any_of(m.warnings.begin(), m.warnings.end(), [&](const Warning& x) {
                return x.code == "role-stand-in" && x.message.find(joint) != std::string::npos;
            })) << joint;
        }
    // And it analyses: the body height is along the detected up axis, the clip has keyposes
    // wherever it has enough frames.
    const Analysis a = analyze(clip);
    EXPECT_GT(a.bodyHeight, 0);
    if (a.frames > 50) {
        EXPECT_FALSE(a.keyposes.empty());
    }
}

INSTANTIATE_TEST_SUITE_P(
    MocapWild, WildHumanRoles,
    ::testing::Values(
        WildHuman{"bvhio__example.bvh",
                  {"LeftUpArm", "RightUpArm", "LeftLowArm", "RightLowArm", "LeftHand", "RightHand",
                   "LeftHand_End", "RightHand_End", "LeftLowLeg", "RightLowLeg", "LeftFoot",
                   "RightFoot", "LeftFoot_End", "RightFoot_End", "Neck", "Head"},
                  "+Y", true, true},
        WildHuman{"bvhtoolbox__walk01.bvh",
                  {"LeftArm", "RightArm", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand",
                   "LeftHand_End", "RightHand_End", "LeftLeg", "RightLeg", "LeftFoot", "RightFoot",
                   "LeftFoot_End", "RightFoot_End", "Neck", "Head"},
                  "+Y", true, true},
        WildHuman{"fair-animdraw__dab.bvh",
                  {"LeftArm", "RightArm", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand",
                   "LeftHandEnd", "RightHandEnd", "LeftLeg", "RightLeg", "LeftFoot", "RightFoot",
                   "LeftToeBase", "RightToeBase", "Neck", "Head"},
                  "+Z", false, false},
        WildHuman{"mocapbank__test_mocapbank.bvh",
                  {"LeftShoulder", "RightShoulder", "LeftElbow", "RightElbow", "LeftWrist",
                   "RightWrist", "LeftWrist_End", "RightWrist_End", "LeftKnee", "RightKnee",
                   "LeftAnkle", "RightAnkle", "LeftAnkle_End", "RightAnkle_End", "Neck", "Head"},
                  "+Y", true, true},
        WildHuman{"pybvh__bvh_example.bvh",
                  {"LeftArm", "RightArm", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand",
                   "LeftHand_End", "RightHand_End", "LeftLeg", "RightLeg", "LeftFoot", "RightFoot",
                   "LeftToeBase", "RightToeBase", "Neck", "Head"},
                  "+Z", true, false},
        WildHuman{"pybvh__bvh_test3.bvh",
                  {"LeftArm", "RightArm", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand",
                   "LeftHandIndex1", "RightHandIndex1", "LeftLeg", "RightLeg", "LeftFoot",
                   "RightFoot", "LeftForeFoot", "RightForeFoot", "Neck", "Head"},
                  "+Y", false, false}),
    [](const auto& info) { return test::testName(info.param.file); });

class WildOtherSkeletons : public ::testing::TestWithParam<const char*> {};

TEST_P(WildOtherSkeletons, AnalyseInGenericModeWithItsWarning)
{
    KEYPOSE_REQUIRE_WILD(GetParam(), path);
    const Clip clip = loadClip(path.string());
    const Analysis a = analyze(clip);
    EXPECT_TRUE(a.roles.generic);
    EXPECT_TRUE(a.roleJoints.empty());
    EXPECT_EQ(a.roles.featureJoints.size(), size_t(clip.skeleton.jointCount() - 1));
    EXPECT_TRUE(hasWarning(a.warnings, "generic-skeleton"));
    EXPECT_EQ(a.speed.size(), std::max(0, a.lastFrame - a.firstFrame));
}

// Three VR trackers (not a body) and a hand-written four-joint figure without arms.
INSTANTIATE_TEST_SUITE_P(MocapWild, WildOtherSkeletons,
                         ::testing::Values("godot-vr__test.bvh", "pybvh__rotation_first_root.bvh"),
                         [](const auto& info) { return test::testName(info.param); });

TEST(WildFiles, EveryFileOpensAndAnalyses)
{
    KEYPOSE_REQUIRE_WILD("SOURCES.md", sources);
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(wildDir())) {
        if (e.path().extension() != ".bvh")
            continue;
        ++files;
        EXPECT_NO_THROW(analyze(loadClip(e.path().string()))) << e.path();
    }
    EXPECT_GE(files, 8);
}

}  // namespace
}  // namespace keypose

namespace keypose {
namespace {

// What thumbnails and the command line draw (uprightForDrawing): a Z-up file's head ends up
// above its feet along +Y — read off the rest pose's joint positions, not off the detector —
// and a Y-up clip is returned with exactly its own values.
TEST(UprightForDrawing, ZUpFileStandsOnYAndYUpClipIsUntouched)
{
    KEYPOSE_REQUIRE_WILD("fair-animdraw__dab.bvh", dab);
    const Clip original = loadClip(dab.string());
    const Clip drawn = uprightForDrawing(original);
    const RoleMap roles = findRoles(original.skeleton);
    const int head = roles.joints[static_cast<int>(Role::Head)];
    const int foot = roles.joints[static_cast<int>(Role::LAnkle)];
    const Pose before = restPose(original.skeleton);
    const Pose after = restPose(drawn.skeleton);
    // In the file the body stands along Z; drawn, along Y, with the same length.
    const Eigen::Vector3d fileSpan = before.positions[head] - before.positions[foot];
    const Eigen::Vector3d drawnSpan = after.positions[head] - after.positions[foot];
    EXPECT_GT(std::abs(fileSpan.z()), 2 * std::abs(fileSpan.y()));
    EXPECT_GT(drawnSpan.y(), 0.8 * drawnSpan.norm());
    EXPECT_NEAR(drawnSpan.norm(), fileSpan.norm(), 1e-9 * fileSpan.norm());

    const Clip walk = loadClip((test::mocapDir() / "bvh/07_01.bvh").string());
    const Clip same = uprightForDrawing(walk);
    EXPECT_TRUE(same.motion.values == walk.motion.values);
    EXPECT_EQ(same.skeleton.offsets, walk.skeleton.offsets);
}

}  // namespace
}  // namespace keypose
