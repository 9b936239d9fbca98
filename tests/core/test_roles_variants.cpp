// Synthetic skeletons made from real clips at test time: renamed into each naming convention,
// meaningless names, mirrored, rotated to Z up, scaled by 100, fingers / toes / neck removed.
// Each must give the same roles (or the documented stand-ins) and the same keyposes.
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "core/kinematics/upright.h"
#include "skeleton_variants.h"
#include "test_support.h"

#include <cctype>

namespace keypose {
namespace {

struct Source {
    const char* file;
    const char* hands[2];  // wrists (their children are the fingers)
    const char* feet[2];   // ankles
    std::vector<const char*> neck;  // joints between the chest and the head
    const char* chest;
};

const Source kSources[] = {
    {"bvh/05_20.bvh", {"LeftHand", "RightHand"}, {"LeftFoot", "RightFoot"}, {"Neck", "Neck1"}, "Spine1"},
    {"bvh/131_01.bvh", {"LeftWrist", "RightWrist"}, {"LeftAnkle", "RightAnkle"},
     {"lowerneck", "Neck"}, "Chest2"},
};

// Side and body part of a CMU joint name: "LeftArm" -> (L, "Arm"), "LHipJoint" -> (L, "HipJoint"),
// "lhand" -> (l, "hand"); centre joints -> (0, name).
std::pair<char, std::string> parse(const std::string& n)
{
    if (n.rfind("Left", 0) == 0)
        return {'L', n.substr(4)};
    if (n.rfind("Right", 0) == 0)
        return {'R', n.substr(5)};
    const bool sideLetter = !n.empty() && std::string("LlRr").find(n[0]) != std::string::npos;
    if (sideLetter && n.size() > 1 && (std::isupper(static_cast<unsigned char>(n[1])) || n.substr(1) == "hand"))
        return {static_cast<char>(std::toupper(static_cast<unsigned char>(n[0]))), n.substr(1)};
    return {0, n};
}

std::string lowered(std::string s)
{
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Naming conventions in use, as functions of (side, part).
const std::vector<std::pair<const char*, std::function<std::string(char, const std::string&)>>>&
conventions()
{
    static const std::vector<std::pair<const char*, std::function<std::string(char, const std::string&)>>> k = {
        {"PartLeft", [](char s, const std::string& p) { return p + (s == 'L' ? "Left" : s == 'R' ? "Right" : ""); }},
        {"L_Part", [](char s, const std::string& p) { return s ? std::string(1, s) + "_" + p : p; }},
        {"part_l", [](char s, const std::string& p) { return s ? lowered(p) + "_" + char(std::tolower(s)) : lowered(p); }},
        {"Part.L", [](char s, const std::string& p) { return s ? p + "." + s : p; }},
        {"lPart", [](char s, const std::string& p) { return s ? std::string(1, char(std::tolower(s))) + p : p; }},
        {"Bip01 L Part", [](char s, const std::string& p) { return "Bip01 " + (s ? std::string(1, s) + " " : "") + p; }},
        {"PartL", [](char s, const std::string& p) { return s ? p + s : p; }},
        {"left_part", [](char s, const std::string& p) { return (s == 'L' ? "left_" : s == 'R' ? "right_" : "") + lowered(p); }},
    };
    return k;
}

std::string jointOf(const Clip& c, const RoleMap& m, int r) { return c.skeleton.names[m.joints[r]]; }

// The same role points: the same joints, or joints at the same place in the rest pose (a name
// may choose among co-located joints, e.g. LeftWrist and lhand); the series is then identical.
void expectSameRoles(const Skeleton& s, const RoleMap& got, const RoleMap& want, const std::string& what)
{
    const Pose rest = restPose(s);
    for (int r = 0; r < kRoleCount; ++r)
        EXPECT_TRUE(got.joints[r] == want.joints[r] ||
                    (rest.positions[got.joints[r]] - rest.positions[want.joints[r]]).norm() < 1e-9)
            << what << ": " << roleName(static_cast<Role>(r)) << " is " << s.names[got.joints[r]]
            << ", expected " << s.names[want.joints[r]] << " (" << got.scheme << ")";
}

std::string listed(const std::vector<int>& v)
{
    std::string s;
    for (int f : v)
        s += std::to_string(f) + " ";
    return s;
}

// Keyposes equal within `tolerance` frames: the same count, each one near its counterpart, but
// for at most `outliers` of them (variants whose motion changed: a finger's curl is lost when
// the hand's End Site stands in for the finger).
void expectSameKeyposes(const Analysis& a, const Analysis& b, int tolerance, const std::string& what,
                        int outliers = 0)
{
    ASSERT_EQ(a.keyposes.size(), b.keyposes.size())
        << what << ": " << listed(a.keyposes) << "vs " << listed(b.keyposes);
    int far = 0;
    for (size_t i = 0; i < a.keyposes.size(); ++i)
        far += std::abs(a.keyposes[i] - b.keyposes[i]) > tolerance;
    EXPECT_LE(far, outliers) << what << ": " << listed(a.keyposes) << "vs " << listed(b.keyposes);
}

class RoleVariants : public ::testing::TestWithParam<Source> {
protected:
    void SetUp() override
    {
        const std::filesystem::path path = test::mocapDir() / GetParam().file;
        if (!std::filesystem::exists(path)) {
            if (test::inCi())
                FAIL() << "missing real clip " << path;
            GTEST_SKIP() << "missing real clip " << path;
        }
        m_clip = loadClip(path.string());
        m_roles = findRoles(m_clip.skeleton);
        m_analysis = analyze(m_clip);
    }
    Clip m_clip;
    RoleMap m_roles;
    Analysis m_analysis;
};

TEST_P(RoleVariants, RenamedIntoEveryConventionKeepsRolesAndKeyposes)
{
    for (const auto& [name, convention] : conventions()) {
        const Clip v = test::renamed(m_clip, [&](const std::string& n, int) {
            const auto [side, part] = parse(n);
            return convention(side, part);
        });
        const RoleMap m = findRoles(v.skeleton);
        EXPECT_FALSE(m.generic) << name;
        expectSameRoles(v.skeleton, m, m_roles, name);
        EXPECT_EQ(m.pelvis, m_roles.pelvis) << name;
        expectSameKeyposes(m_analysis, analyze(v), 0, name);
    }
    const Clip mixamo = test::renamed(m_clip, [](const std::string& n, int) { return "mixamorig:" + n; });
    expectSameRoles(mixamo.skeleton, findRoles(mixamo.skeleton), m_roles, "mixamorig:");
}

TEST_P(RoleVariants, MeaninglessNamesMapByStructureAndGeometry)
{
    const Clip v = test::renamed(m_clip, [](const std::string&, int j) { return "j" + std::to_string(j * 7 % 101); });
    const RoleMap m = findRoles(v.skeleton);
    EXPECT_EQ(m.scheme, "by structure");
    EXPECT_EQ(m.joints, m_roles.joints);  // left and right from the rest pose alone
    expectSameKeyposes(m_analysis, analyze(v), 0, "meaningless");
}

TEST_P(RoleVariants, MirroredKeepsNamedSidesAndSwapsUnnamedOnes)
{
    const Clip mirrored = test::mirroredX(m_clip);
    // The helper mirrors world positions exactly.
    const Pose a = poseAt(m_clip, 10), b = poseAt(mirrored, 10);
    for (int j = 0; j < m_clip.skeleton.jointCount(); ++j)
        ASSERT_LT((b.positions[j] - Eigen::Vector3d(-a.positions[j].x(), a.positions[j].y(),
                                                      a.positions[j].z())).norm(), 1e-3);
    // Names say the side: the roles do not move.
    EXPECT_EQ(findRoles(mirrored.skeleton).joints, m_roles.joints);
    expectSameKeyposes(m_analysis, analyze(mirrored), 0, "mirrored");
    // Without names the mirrored left arm is a right arm.
    const Clip anonymous = test::renamed(mirrored, [](const std::string&, int j) { return "j" + std::to_string(j); });
    const RoleMap m = findRoles(anonymous.skeleton);
    for (int r = 0; r < 14; ++r)
        EXPECT_EQ(m.joints[r], m_roles.joints[r ^ 1]) << roleName(static_cast<Role>(r));
    EXPECT_EQ(m.joints[14], m_roles.joints[14]);
    EXPECT_EQ(m.joints[15], m_roles.joints[15]);
    expectSameKeyposes(m_analysis, analyze(anonymous), 0, "mirrored, no names");
}

TEST_P(RoleVariants, ZUpIsDetectedAndMeasuredAlongZ)
{
    const Clip v = test::rotatedToZUp(m_clip);
    const Pose a = poseAt(m_clip, 10), b = poseAt(v, 10);
    for (int j = 0; j < m_clip.skeleton.jointCount(); ++j)
        ASSERT_LT((b.positions[j] - Eigen::Vector3d(a.positions[j].x(), -a.positions[j].z(),
                                                      a.positions[j].y())).norm(), 1e-3);
    const RoleMap m = findRoles(v.skeleton);
    EXPECT_EQ(m_roles.up.text(), "+Y");
    EXPECT_EQ(m.up.text(), "+Z");
    EXPECT_TRUE(m.up.detected);
    EXPECT_EQ(m.joints, m_roles.joints);
    const Analysis z = analyze(v);
    EXPECT_NEAR(z.bodyHeight, m_analysis.bodyHeight, 1e-9 * m_analysis.bodyHeight);
    expectSameKeyposes(m_analysis, z, 0, "Z up");
    // Stood upright again (what the views draw): every position back where it was.
    const Clip up = uprightClip(v, m.up);
    const Pose c = poseAt(up, 10);
    for (int j = 0; j < m_clip.skeleton.jointCount(); ++j)
        ASSERT_LT((c.positions[j] - a.positions[j]).norm(), 1e-3) << m_clip.skeleton.names[j];
    EXPECT_EQ(findRoles(up.skeleton).up.text(), "+Y");
    // Both ways round at once: anonymous and Z up.
    const Clip both = test::renamed(v, [](const std::string&, int j) { return "j" + std::to_string(j); });
    EXPECT_EQ(findRoles(both.skeleton).joints, m_roles.joints);
}

TEST_P(RoleVariants, ScaledBy100KeepsEverythingButTheHeight)
{
    const Clip v = test::scaled(m_clip, 100.0);
    EXPECT_EQ(findRoles(v.skeleton).joints, m_roles.joints);
    const Analysis s = analyze(v);
    EXPECT_NEAR(s.bodyHeight, 100.0 * m_analysis.bodyHeight, 1e-6 * s.bodyHeight);
    expectSameKeyposes(m_analysis, s, 0, "x100");
}

// Fingers (or toes) removed as files without them have it: the hand (foot) ends in an End Site
// where the finger (toe) joint was. The End Site stands in; the keyposes stay within 2 frames.
// Without the End Site too, the hand (foot) itself stands in.
void checkTipRemoved(const Clip& clip, const RoleMap& roles, const Analysis& analysis,
                     const char* const ends[2], Role leftTip)
{
    const int tip = static_cast<int>(leftTip);
    const Clip bare = test::withoutJoints(clip, test::descendantsOf(clip.skeleton, {ends[0], ends[1]}));
    Clip withEnds = bare;
    for (int side = 0; side < 2; ++side) {
        const int end = clip.skeleton.find(ends[side]);
        withEnds = test::withEndSite(withEnds, ends[side],
                                     test::restOffsetFrom(clip.skeleton, end, roles.joints[tip + side]));
    }
    for (const Clip* v : std::vector<const Clip*>{&withEnds, &bare}) {
        const RoleMap m = findRoles(v->skeleton);
        ASSERT_FALSE(m.generic);
        for (int side = 0; side < 2; ++side) {
            const std::string want = std::string(ends[side]) + (v == &withEnds ? "_End" : "");
            EXPECT_EQ(jointOf(*v, m, tip + side), want);
            EXPECT_EQ(m.source[tip + side], RoleSource::StandIn);
            EXPECT_TRUE(std::any_of(m.warnings.begin(), m.warnings.end(), [&](const Warning& w) {
                return w.code == "role-stand-in" && w.message.find("'" + want + "'") != std::string::npos;
            })) << want;
        }
        for (int r = 0; r < kRoleCount; ++r)
            if (r != tip && r != tip + 1) {
                EXPECT_EQ(jointOf(*v, m, r), jointOf(clip, roles, r)) << roleName(static_cast<Role>(r));
            }
    }
    expectSameKeyposes(analysis, analyze(withEnds), 2, "End Site stand-in", 1);
    EXPECT_FALSE(analyze(bare).keyposes.empty());
}

TEST_P(RoleVariants, FingersRemovedTheHandsEndSiteOrTheHandStandsIn)
{
    checkTipRemoved(m_clip, m_roles, m_analysis, GetParam().hands, Role::LFinger);
}

TEST_P(RoleVariants, ToesRemovedTheFootsEndSiteOrTheFootStandsIn)
{
    checkTipRemoved(m_clip, m_roles, m_analysis, GetParam().feet, Role::LToe);
}

TEST_P(RoleVariants, NeckRemovedTheJointBelowTheHeadStandsIn)
{
    const Source& src = GetParam();
    std::vector<bool> drop(m_clip.skeleton.jointCount(), false);
    for (const char* n : src.neck)
        drop[m_clip.skeleton.find(n)] = true;
    const Clip v = test::withoutJoints(m_clip, drop);
    const RoleMap m = findRoles(v.skeleton);
    ASSERT_FALSE(m.generic);
    EXPECT_EQ(jointOf(v, m, static_cast<int>(Role::Neck)), src.chest);
    EXPECT_TRUE(m.isStandIn(Role::Neck));
    EXPECT_EQ(jointOf(v, m, static_cast<int>(Role::Head)), "Head");
    const auto it = std::find_if(m.warnings.begin(), m.warnings.end(),
                                 [](const Warning& w) { return w.message.rfind("Neck:", 0) == 0; });
    ASSERT_NE(it, m.warnings.end());
    EXPECT_NE(it->message.find(src.chest), std::string::npos) << it->message;
    expectSameKeyposes(m_analysis, analyze(v), 2, "no neck");
}

TEST_P(RoleVariants, UpperBodyOnlyOpensInGenericMode)
{
    // Legs cut off at the hips: part of a body, not the paper's joint set.
    const Skeleton& s = m_clip.skeleton;
    std::vector<bool> drop(s.jointCount(), false);
    for (int j = 0; j < s.jointCount(); ++j)
        drop[j] = (s.parents[j] >= 0 && drop[s.parents[j]]) || s.names[j] == "LHipJoint" ||
                  s.names[j] == "RHipJoint";
    const Clip v = test::withoutJoints(m_clip, drop);
    const Analysis a = analyze(v);
    EXPECT_TRUE(a.roles.generic);
    EXPECT_EQ(a.roles.featureJoints.size(), size_t(v.skeleton.jointCount() - 1));
    EXPECT_TRUE(std::any_of(a.warnings.begin(), a.warnings.end(),
                            [](const Warning& w) { return w.code == "generic-skeleton"; }));
    EXPECT_FALSE(a.keyposes.empty());
}

INSTANTIATE_TEST_SUITE_P(SharedClips, RoleVariants, ::testing::ValuesIn(kSources),
                         [](const auto& info) { return test::testName(info.param.file); });

}  // namespace
}  // namespace keypose
