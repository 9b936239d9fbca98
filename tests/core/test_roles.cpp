// Joint roles from names: every naming scheme of METHOD.md, overrides, and clear errors.
#include "core/formats/clip_loader.h"
#include "core/kinematics/joint_roles.h"
#include "test_support.h"

#include <filesystem>
#include <fstream>
#include <set>

namespace keypose {
namespace {

// A flat skeleton with the given joint names (structure is irrelevant to role finding).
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

TEST(JointRoles, MixamoPrefixIsIgnored)
{
    const Skeleton s = skeletonNamed(
        {"mixamorig:Hips", "mixamorig:Neck", "mixamorig:Head", "mixamorig:LeftShoulder",
         "mixamorig:LeftArm", "mixamorig:LeftForeArm", "mixamorig:LeftHand",
         "mixamorig:LeftHandIndex1", "mixamorig:RightShoulder", "mixamorig:RightArm",
         "mixamorig:RightForeArm", "mixamorig:RightHand", "mixamorig:RightHandIndex1",
         "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot", "mixamorig:LeftToeBase",
         "mixamorig:RightUpLeg", "mixamorig:RightLeg", "mixamorig:RightFoot",
         "mixamorig:RightToeBase"});
    const RoleMap m = findRoles(s);
    EXPECT_EQ(m.scheme, "cmu-cgspeed-mb");
    // LeftShoulder is the clavicle in this scheme: the shoulder joint is LeftArm.
    EXPECT_EQ(jointOf(s, m, Role::LShoulder), "mixamorig:LeftArm");
    EXPECT_EQ(jointOf(s, m, Role::RKnee), "mixamorig:RightLeg");
    EXPECT_EQ(jointOf(s, m, Role::LToe), "mixamorig:LeftToeBase");
}

TEST(JointRoles, ThreeDsMaxShoulderIsTheShoulder)
{
    const Skeleton s = skeletonNamed(
        {"Hips", "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist", "LFingers", "RightCollar",
         "RightShoulder", "RightElbow", "RightWrist", "RFingers", "LeftHip", "LeftKnee",
         "LeftAnkle", "LeftToe", "RightHip", "RightKnee", "RightAnkle", "RightToe", "Neck", "Head"});
    const RoleMap m = findRoles(s);
    EXPECT_EQ(m.scheme, "joint-named");
    EXPECT_EQ(jointOf(s, m, Role::LShoulder), "LeftShoulder");
    EXPECT_EQ(jointOf(s, m, Role::LFinger), "LFingers");
}

TEST(JointRoles, UnityUnrealBlenderAndPrefixedSchemes)
{
    const Skeleton unity = skeletonNamed(
        {"Hips", "LeftUpperArm", "LeftLowerArm", "LeftHand", "LeftIndexProximal", "RightUpperArm",
         "RightLowerArm", "RightHand", "RightIndexProximal", "LeftUpperLeg", "LeftLowerLeg",
         "LeftFoot", "LeftToes", "RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToes", "Neck",
         "Head"});
    EXPECT_EQ(findRoles(unity).scheme, "unity-humanoid");

    const Skeleton unreal = skeletonNamed(
        {"root", "pelvis", "upperarm_l", "lowerarm_l", "hand_l", "index_01_l", "upperarm_r",
         "lowerarm_r", "hand_r", "index_01_r", "calf_l", "foot_l", "ball_l", "calf_r", "foot_r",
         "ball_r", "neck_01", "head"});
    const RoleMap um = findRoles(unreal);
    EXPECT_EQ(um.scheme, "unreal");
    EXPECT_EQ(unreal.names[um.pelvis], "pelvis");

    const Skeleton blender = skeletonNamed(
        {"hips", "upper_arm.L", "forearm.L", "hand.L", "hand.L_End", "upper_arm.R", "forearm.R",
         "hand.R", "hand.R_End", "shin.L", "foot.L", "toe.L", "shin.R", "foot.R", "toe.R", "neck",
         "head"});
    EXPECT_EQ(findRoles(blender).scheme, "blender");

    const Skeleton prefixed = skeletonNamed(
        {"Pelvis", "L_UpperArm", "L_Forearm", "L_Hand", "L_Finger", "R_UpperArm", "R_Forearm",
         "R_Hand", "R_Finger", "l_calf", "l_foot", "l_toe", "r_calf", "r_foot", "r_toe", "Neck",
         "Head"});
    const RoleMap pm = findRoles(prefixed);
    EXPECT_EQ(pm.scheme, "prefixed");
    EXPECT_EQ(jointOf(prefixed, pm, Role::RKnee), "r_calf");
}

TEST(JointRoles, MissingRolesAreNamed)
{
    const Skeleton s = skeletonNamed({"Hips", "LeftArm", "LeftForeArm", "LeftHand", "Neck", "Head"});
    try {
        findRoles(s);
        FAIL() << "expected AnalysisError";
    } catch (const AnalysisError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("RShoulder"), std::string::npos) << what;
        EXPECT_NE(what.find("LKnee"), std::string::npos) << what;
        EXPECT_EQ(what.find("LShoulder,"), std::string::npos) << what;  // it was found
        EXPECT_NE(what.find("cmu-cgspeed-mb"), std::string::npos) << what;
    }
}

TEST(JointRoles, OverridesWinAndFillGaps)
{
    Skeleton s = skeletonNamed(
        {"Hips", "LeftArm", "LeftForeArm", "LeftHand", "LeftHandIndex1", "RightArm", "RightForeArm",
         "RightHand", "RightHandIndex1", "LeftLeg", "LeftFoot", "LeftToeBase", "RightLeg",
         "RightFoot", "RightToeBase", "Neck", "Head", "Skull"});
    const RoleMap m = findRoles(s, {{"Head", "Skull"}});
    EXPECT_EQ(jointOf(s, m, Role::Head), "Skull");
    // A role missing from the names is supplied by the mapping.
    s.names[s.find("RightToeBase")] = "RToeTip";
    EXPECT_THROW(findRoles(s), AnalysisError);
    EXPECT_EQ(jointOf(s, findRoles(s, {{"RToe", "RToeTip"}}), Role::RToe), "RToeTip");
    EXPECT_THROW(findRoles(s, {{"RToe", "NoSuchJoint"}}), AnalysisError);
    EXPECT_THROW(findRoles(s, {{"Tail", "Hips"}}), AnalysisError);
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

struct RealClipScheme {
    const char* file;
    const char* scheme;
};

class RealClipRoles : public ::testing::TestWithParam<RealClipScheme> {};

TEST_P(RealClipRoles, SchemeIsRecognised)
{
    KEYPOSE_REQUIRE_MOCAP(GetParam().file, path);
    const Clip clip = loadClip(path.string());
    const RoleMap m = findRoles(clip.skeleton);
    EXPECT_EQ(m.scheme, GetParam().scheme);
    // 16 distinct joints.
    std::set<int> distinct(m.joints.begin(), m.joints.end());
    EXPECT_EQ(distinct.size(), 16u);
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

}  // namespace
}  // namespace keypose
