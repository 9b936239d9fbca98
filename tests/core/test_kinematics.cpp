// Forward kinematics against the Python reference (bvh.py / asfamc.py forward_kinematics) on
// real clips, to 1e-9 relative; plus conventions checked on hand-made skeletons.
#include "core/formats/asf_amc.h"
#include "core/formats/bvh.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/pose_features.h"
#include "tests/core/test_support.h"

#include <Eigen/Geometry>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <unistd.h>

namespace keypose {
namespace {

std::filesystem::path referenceDir()
{
    if (const char* env = std::getenv("KEYPOSE_REFERENCE_DIR"); env && *env)
        return env;
    return KEYPOSE_DEFAULT_REFERENCE_DIR;
}

struct RefPoint {
    int frame;
    std::string name;
    Eigen::Vector3d p;
};

// Runs tests/scripts/fk_reference.py; false (with the reason) when python/numpy/the reference
// are missing.
bool runReference(const std::vector<std::string>& args, const std::vector<int>& frames,
    std::vector<RefPoint>& out, std::string& why)
{
    const std::filesystem::path script = test::testDataDir() / ".." / "scripts" / "fk_reference.py";
    const std::filesystem::path outFile = std::filesystem::temp_directory_path()
        / ("keypose_fk_" + std::to_string(::getpid()) + "_" + std::to_string(out.size()) + ".txt");
    std::string cmd
        = "/usr/bin/python3 '" + script.string() + "' '" + referenceDir().string() + "'";
    for (const auto& a : args)
        cmd += " '" + a + "'";
    cmd += " '" + outFile.string() + "'";
    for (int f : frames)
        cmd += " " + std::to_string(f);
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
        why = "reference FK failed (rc " + std::to_string(rc) + "): " + cmd;
        return false;
    }
    std::ifstream in(outFile);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ss(line);
        ss.imbue(std::locale::classic());
        RefPoint r;
        ss >> r.frame >> r.name >> r.p.x() >> r.p.y() >> r.p.z();
        out.push_back(r);
    }
    std::filesystem::remove(outFile);
    return !out.empty();
}

void compareWithReference(
    const Clip& clip, const std::vector<std::string>& args, const std::vector<int>& frames)
{
    std::vector<RefPoint> ref;
    std::string why;
    if (!runReference(args, frames, ref, why)) {
        if (test::inCi())
            FAIL() << why << " (CI=true: python3 with numpy/scipy is required)";
        GTEST_SKIP() << why;
    }
    ASSERT_EQ(ref.size(), frames.size() * clip.skeleton.jointCount());
    double scale = 1.0;
    for (const auto& r : ref)
        scale = std::max(scale, r.p.cwiseAbs().maxCoeff());
    double worst = 0.0;
    Pose pose;
    std::size_t k = 0;
    for (int f : frames) {
        computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
        for (int j = 0; j < clip.skeleton.jointCount(); ++j, ++k) {
            ASSERT_EQ(ref[k].frame, f);
            ASSERT_EQ(ref[k].name, clip.skeleton.names[j]);
            worst = std::max(worst, (pose.positions[j] - ref[k].p).cwiseAbs().maxCoeff() / scale);
        }
    }
    EXPECT_LT(worst, 1e-9) << clip.name() << ": worst relative difference " << worst;
    ::testing::Test::RecordProperty(
        "worst_relative_difference_" + clip.name(), std::to_string(worst));
    std::cout << clip.name() << ": worst relative FK difference vs Python " << worst << "\n";
}

TEST(Kinematics, MatchesPythonReferenceOnRealBvhClips)
{
    for (const char* rel : { "bvh/07_01.bvh", "bvh/131_01.bvh", "bvh/05_20.bvh",
             "bvh-other/bandainamco_dataset-1_walk_normal_001.bvh" }) {
        SCOPED_TRACE(rel);
        KEYPOSE_REQUIRE_MOCAP(rel, path);
        const Clip clip = loadBvh(path.string());
        const int n = clip.motion.frameCount();
        compareWithReference(clip, { path.string() }, { 0, 1, n / 3, n / 2, n - 1 });
    }
}

TEST(Kinematics, MatchesPythonReferenceOnAsfAmc)
{
    for (const auto& [asfRel, amcRel] : std::vector<std::pair<std::string, std::string>> {
             { "asf-amc/07.asf", "asf-amc/07_02.amc" },
             { "asf-amc/93.asf", "asf-amc/93_04.amc" } }) {
        SCOPED_TRACE(amcRel);
        KEYPOSE_REQUIRE_MOCAP(asfRel, asf);
        KEYPOSE_REQUIRE_MOCAP(amcRel, amc);
        const Clip clip = loadAsfAmc(asf.string(), amc.string());
        const int n = clip.motion.frameCount();
        compareWithReference(clip, { amc.string(), asf.string() }, { 0, 7, n / 2, n - 1 });
    }
}

Skeleton chain()
{
    Skeleton s;
    s.addJoint("root", -1, { 1, 2, 3 },
        { Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation,
            Channel::Xrotation });
    s.addJoint("arm", 0, { 0, 10, 0 }, { Channel::Yrotation });
    s.addJoint("arm_End", 1, { 5, 0, 0 }, {}, true);
    return s;
}

TEST(Kinematics, ComposesRotationsIntrinsicallyInFileOrder)
{
    const Skeleton s = chain();
    const float v[] = { 4, 5, 6, 90, 90, 90 };
    Pose pose;
    computePose(s, v, pose);
    const double d = 3.14159265358979323846 / 2;
    const Eigen::Matrix3d rz = Eigen::AngleAxisd(d, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Matrix3d rx = Eigen::AngleAxisd(d, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d ry = Eigen::AngleAxisd(d, Eigen::Vector3d::UnitY()).toRotationMatrix();
    // Position channels replace the offset (1,2,3) -> (4,5,6).
    EXPECT_TRUE(pose.positions[0].isApprox(Eigen::Vector3d(4, 5, 6)));
    EXPECT_TRUE(pose.rotations[0].isApprox(rz * rx));
    EXPECT_TRUE(
        pose.positions[1].isApprox(Eigen::Vector3d(4, 5, 6) + rz * rx * Eigen::Vector3d(0, 10, 0)));
    EXPECT_TRUE(pose.rotations[2].isApprox(rz * rx * ry));
    EXPECT_TRUE(
        pose.positions[2].isApprox(pose.positions[1] + rz * rx * ry * Eigen::Vector3d(5, 0, 0)));
}

TEST(Kinematics, AxisFrameConjugatesTheLocalRotation)
{
    Skeleton s = chain();
    const Eigen::Matrix3d c
        = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    s.axes[1] = c;
    const float v[] = { 0, 0, 0, 0, 0, 40 };
    Pose pose;
    computePose(s, v, pose);
    const Eigen::Matrix3d m
        = Eigen::AngleAxisd(40 * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitY())
              .toRotationMatrix();
    EXPECT_TRUE(pose.rotations[1].isApprox(c * m * c.transpose(), 1e-12));
}

TEST(Kinematics, RestPoseIsTheOffsetsAndReusingThePoseKeepsItsStorage)
{
    const Skeleton s = chain();
    const Pose rest = restPose(s);
    EXPECT_EQ(rest.positions[0], Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(rest.positions[1], Eigen::Vector3d(1, 12, 3));
    EXPECT_EQ(rest.positions[2], Eigen::Vector3d(6, 12, 3));
    Pose pose;
    const float a[] = { 0, 0, 0, 10, 20, 30 };
    computePose(s, a, pose);
    const auto* positions = pose.positions.data();
    const auto* rotations = pose.rotations.data();
    computePose(s, a, pose);
    EXPECT_EQ(pose.positions.data(), positions);
    EXPECT_EQ(pose.rotations.data(), rotations);
}

TEST(Kinematics, PoseAtChecksTheFrame)
{
    Clip clip;
    clip.skeleton = chain();
    clip.motion.values = ChannelMatrix::Zero(2, 6);
    clip.motion.values(1, 0) = 7;
    EXPECT_DOUBLE_EQ(poseAt(clip, 1).positions[0].x(), 7.0);
    EXPECT_THROW(poseAt(clip, 2), std::out_of_range);
    EXPECT_THROW(poseAt(clip, -1), std::out_of_range);
}

} // namespace
} // namespace keypose

namespace keypose {
namespace {

// Generic mode's pose vector (docs/method.md): every joint but the root, in the root frame,
// over the rest pose's extent — checked against full FK of every joint (poseAt), not the
// reduced skeleton principalJointSeries evaluates.
TEST(PoseFeatures, GenericSeriesIsEveryJointInTheRootFrameOverTheExtent)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/05_20.bvh", path);
    Clip clip = loadBvh(path.string());
    RoleMap roles;
    roles.generic = true;
    roles.pelvis = 0;
    for (int j = 1; j < clip.skeleton.jointCount(); ++j)
        roles.featureJoints.push_back(j);
    const double extent = restExtent(clip.skeleton);
    EXPECT_DOUBLE_EQ(restBodyHeight(clip.skeleton, roles), extent);
    // The extent by hand: the largest side of the rest pose's box.
    const Pose rest = restPose(clip.skeleton);
    Eigen::Vector3d lo = rest.positions[0], hi = lo;
    for (const auto& p : rest.positions) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    EXPECT_NEAR(extent, (hi - lo).maxCoeff(), 1e-12);
    const Eigen::MatrixXd series = principalJointSeries(clip, roles, 10, 19, extent);
    ASSERT_EQ(series.cols(), 3 * (clip.skeleton.jointCount() - 1));
    for (int f = 10; f < 20; ++f) {
        const Pose pose = poseAt(clip, f);
        for (int j = 1; j < clip.skeleton.jointCount(); ++j) {
            const Eigen::Vector3d want =
                pose.rotations[0].transpose() * (pose.positions[j] - pose.positions[0]) / extent;
            for (int a = 0; a < 3; ++a)
                EXPECT_NEAR(series(f - 10, 3 * (j - 1) + a), want[a], 1e-9) << clip.skeleton.names[j];
        }
    }
}

}  // namespace
}  // namespace keypose

#include "core/kinematics/batch_trig.h"
#include "core/kinematics/joint_roles.h"

#include <cmath>
#include <limits>

namespace keypose {
namespace {

// The vectorised sin / cos (libmvec) against std::sin / std::cos, within glibc's documented 4 ULP,
// on every rotation value of a real clip and on lengths that are not a multiple of the vector
// width (the loops' scalar tails), and on hand-picked angles (quadrant edges, large, tiny).
TEST(BatchTrig, AgreesWithStdSinCosOnARealClipsAngles)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/13_10.bvh", path);
    const Clip clip = loadBvh(path.string());
    std::vector<float> degrees;
    for (int j = 0; j < clip.skeleton.jointCount(); ++j)
        for (std::size_t k = 0; k < clip.skeleton.channels[j].size(); ++k)
            if (isRotation(clip.skeleton.channels[j][k]))
                for (int f = 0; f < clip.motion.frameCount(); ++f)
                    degrees.push_back(clip.motion.values(f, clip.skeleton.firstChannel[j] + k));
    for (float d : { 0.0f, 90.0f, -90.0f, 180.0f, -180.0f, 360.0f, 45.0f, 1e-30f, -1e-7f, 12345.678f,
             -98765.4f, 1e6f })
        degrees.push_back(d);
    ASSERT_GT(degrees.size(), 100000u);
    const double ulp = std::numeric_limits<double>::epsilon();
    for (std::size_t n : { std::size_t(0), std::size_t(1), std::size_t(3), std::size_t(7),
             degrees.size() }) {
        std::vector<double> s(n + 1, -7.0), c(n + 1, -7.0);
        sinCosDegrees(degrees.data() + (degrees.size() - n), n, s.data(), c.data());
        double worst = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double a = static_cast<double>(degrees[degrees.size() - n + i]) *
                             (3.14159265358979323846 / 180.0);
            worst = std::max({ worst, std::abs(s[i] - std::sin(a)), std::abs(c[i] - std::cos(a)) });
        }
        EXPECT_LE(worst, 4 * ulp) << "n = " << n;
        EXPECT_EQ(s[n], -7.0) << "wrote past the end";
        EXPECT_EQ(c[n], -7.0) << "wrote past the end";
    }
}

// principalJointSeries (blocks of frames, vectorised sin / cos, reduced skeleton) against full FK
// of every frame (poseAt: std::sin / std::cos, the whole skeleton), over clips longer than one
// block, a BVH and an ASF/AMC (axis frames), in the pelvis frame over the body height (Eq. 1).
TEST(PoseFeatures, PrincipalSeriesEqualsFullForwardKinematicsOnEveryFrame)
{
    KEYPOSE_REQUIRE_MOCAP("bvh/131_01.bvh", bvhPath);
    KEYPOSE_REQUIRE_MOCAP("asf-amc/131_04.amc", amcPath);
    KEYPOSE_REQUIRE_MOCAP("asf-amc/131.asf", asfPath);
    for (const Clip& clip : { loadBvh(bvhPath.string()),
             loadAsfAmc(asfPath.string(), amcPath.string()) }) {
        const RoleMap roles = findRoles(clip.skeleton);
        ASSERT_FALSE(roles.generic) << clip.name();
        const double height = restBodyHeight(clip.skeleton, roles);
        const int first = 3, last = clip.motion.frameCount() - 2;
        ASSERT_GT(last - first + 1, 600) << "the clip should span more than one block";
        const Eigen::MatrixXd series = principalJointSeries(clip, roles, first, last, height);
        ASSERT_EQ(series.rows(), last - first + 1);
        double worst = 0;
        for (int f = first; f <= last; ++f) {
            const Pose pose = poseAt(clip, f);
            const Eigen::Vector3d& root = pose.positions[roles.pelvis];
            for (std::size_t r = 0; r < roles.featureJoints.size(); ++r) {
                const Eigen::Vector3d want = pose.rotations[roles.pelvis].transpose() *
                                             (pose.positions[roles.featureJoints[r]] - root) / height;
                for (int a = 0; a < 3; ++a)
                    worst = std::max(worst, std::abs(series(f - first, 3 * r + a) - want[a]));
            }
        }
        // Body heights; a few ULP of trig through a 10-joint chain is ~1e-15.
        EXPECT_LT(worst, 1e-12) << clip.name();
    }
}

}  // namespace
}  // namespace keypose
