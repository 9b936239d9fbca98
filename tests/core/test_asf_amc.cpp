// CMU ASF/AMC reader: every real .amc loads with its .asf and the frame counts of SOURCES.md;
// skeleton construction, dof columns, units and axis orders on a hand-made skeleton; the same
// CMU trial read from ASF/AMC and from BVH gives the same joint trajectories.
#include "core/formats/asf_amc.h"
#include "core/formats/bvh.h"
#include "core/formats/clip_loader.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/core/test_support.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <unistd.h>

namespace keypose {
namespace {

using test::readFile;

std::filesystem::path tiny(const char* name)
{
    return test::testDataDir() / "asf" / name;
}

constexpr double kPi = 3.14159265358979323846;

TEST(AsfAmc, EveryRealAmcLoadsWithItsAsf)
{
    // Frame counts from SOURCES.md.
    const std::map<std::string, int> frames = { { "93_04.amc", 506 }, { "93_05.amc", 546 },
        { "93_08.amc", 557 }, { "13_17.amc", 4840 }, { "13_29.amc", 4592 }, { "02_07.amc", 2251 },
        { "06_02.amc", 721 }, { "19_15.amc", 1536 }, { "07_02.amc", 329 }, { "06_01.amc", 494 },
        { "07_05.amc", 517 }, { "09_06.amc", 141 }, { "131_04.amc", 1086 },
        { "135_06.amc", 3261 } };
    KEYPOSE_REQUIRE_MOCAP("asf-amc", dir);
    int seen = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".amc")
            continue;
        ++seen;
        const std::string name = e.path().filename().string();
        SCOPED_TRACE(name);
        const Clip clip = loadClip(e.path().string());
        ASSERT_TRUE(frames.count(name));
        EXPECT_EQ(clip.motion.frameCount(), frames.at(name));
        EXPECT_EQ(clip.format, ClipFormat::AsfAmc);
        EXPECT_EQ(clip.firstFrameNumber, 1);
        EXPECT_EQ(std::filesystem::path(clip.skeletonPath).filename().string(),
            name.substr(0, name.find('_')) + ".asf");
        // SOURCES.md: root + 30 bones, plus 7 tips for the leaf bones; root 6 dofs; 29 bones
        // listed per frame (lhipjoint/rhipjoint carry none): 6 + 56 rotation channels.
        EXPECT_EQ(clip.skeleton.jointCount(), 38);
        EXPECT_EQ(clip.skeleton.channelCount(), 62);
        EXPECT_EQ(clip.motion.values.cols(), 62);
        EXPECT_NEAR(clip.motion.fps(), 120.0, 1e-9);
        EXPECT_NEAR(clip.lengthUnitToMetres, 0.0254 / 0.45, 1e-12);
        EXPECT_TRUE(clip.warnings.empty()) << clip.warnings.front().message;
        EXPECT_TRUE(clip.motion.values.allFinite());
    }
    EXPECT_EQ(seen, 14);
}

TEST(AsfAmc, LoadingFromFilesEqualsParsingTheTextReadByTheTest)
{
    // loadAsfAmc reads each file whole in one fread; the test reads them with an ifstream.
    KEYPOSE_REQUIRE_MOCAP("asf-amc/13_17.amc", amc);
    const std::filesystem::path asf = amc.parent_path() / "13.asf";
    const Clip loaded = loadAsfAmc(asf.string(), amc.string());
    const AsfSkeleton skeleton = parseAsf(readFile(asf), asf.string());
    const Clip parsed = parseAmc(readFile(amc), amc.string(), skeleton, 120.0);
    EXPECT_EQ(loaded.skeleton.names, parsed.skeleton.names);
    EXPECT_EQ(loaded.skeleton.offsets, parsed.skeleton.offsets);
    ASSERT_EQ(loaded.motion.frameCount(), 4840);
    EXPECT_EQ(loaded.motion.values, parsed.motion.values);
}

TEST(AsfAmc, TinySkeletonIsBuiltAsTheHeaderSays)
{
    const AsfSkeleton asf = loadAsf(tiny("tiny.asf").string());
    const Skeleton& s = asf.skeleton;
    ASSERT_EQ(s.names,
        (std::vector<std::string> {
            "root", "lfemur", "ltibia", "ltibia_End", "lowerback", "lowerback_End" }));
    EXPECT_EQ(s.parents, (std::vector<int> { -1, 0, 1, 2, 0, 4 }));
    EXPECT_DOUBLE_EQ(asf.lengthScale, 0.45);
    EXPECT_TRUE(asf.degrees);
    // A joint sits at its bone's start: ltibia at lfemur's tip.
    EXPECT_EQ(s.offsets[1], Eigen::Vector3d::Zero());
    EXPECT_EQ(s.offsets[2], Eigen::Vector3d(0, -7, 0));
    EXPECT_EQ(s.offsets[3], Eigen::Vector3d(0, -7, 0));
    EXPECT_EQ(s.offsets[5], Eigen::Vector3d(0, 2, 0));
    EXPECT_TRUE(s.endSite[3]);
    // Root: TX TY TZ then rotations in composition order (axis XYZ -> Rz·Ry·Rx).
    EXPECT_EQ(s.channels[0],
        (std::vector<Channel> { Channel::Xposition, Channel::Yposition, Channel::Zposition,
            Channel::Zrotation, Channel::Yrotation, Channel::Xrotation }));
    EXPECT_EQ(s.channels[1],
        (std::vector<Channel> { Channel::Zrotation, Channel::Yrotation, Channel::Xrotation }));
    EXPECT_EQ(s.channels[2], (std::vector<Channel> { Channel::Xrotation }));
    const Eigen::Matrix3d c20
        = Eigen::AngleAxisd(20 * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_TRUE(s.axes[1].isApprox(c20, 1e-12));
    // AMC dof "rx ry rz" lands in columns Xrot, Yrot, Zrot of the Z,Y,X channel list.
    ASSERT_EQ(asf.dofs.size(), 4u);
    EXPECT_EQ(asf.dofs[0].columns, (std::vector<int> { 0, 1, 2, 5, 4, 3 }));
    EXPECT_EQ(asf.dofs[1].bone, "lfemur");
    EXPECT_EQ(asf.dofs[1].columns, (std::vector<int> { 8, 7, 6 }));
}

TEST(AsfAmc, TinyMotionValuesGoToTheirColumnsAndTheLocalRotationIsCMCt)
{
    const Clip clip = loadAsfAmc(tiny("tiny.asf").string(), tiny("tiny.amc").string(), 60.0);
    ASSERT_EQ(clip.motion.frameCount(), 3);
    EXPECT_DOUBLE_EQ(clip.motion.frameTime, 1.0 / 60.0);
    const auto& v = clip.motion.values;
    EXPECT_FLOAT_EQ(v(1, 4), 90.0f); // root RY
    EXPECT_FLOAT_EQ(v(1, 8), 12.0f); // lfemur rx
    EXPECT_FLOAT_EQ(v(1, 7), -5.0f); // lfemur ry
    EXPECT_FLOAT_EQ(v(1, 6), 7.0f); // lfemur rz
    EXPECT_FLOAT_EQ(v(2, 9), 30.0f); // ltibia rx
    // lowerback is missing from frame 3: zeros and one warning.
    EXPECT_FLOAT_EQ(v(2, 10), 0.0f);
    ASSERT_EQ(clip.warnings.size(), 1u);
    EXPECT_EQ(clip.warnings[0].code, "amc-bone-missing");
    EXPECT_NE(clip.warnings[0].message.find("lowerback"), std::string::npos);

    const Pose pose = poseAt(clip, 1);
    const auto rot = [](int axis, double deg) {
        return Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
    };
    const Eigen::Matrix3d rootR = rot(1, 90);
    const Eigen::Matrix3d c = rot(2, 20);
    const Eigen::Matrix3d m = rot(2, 7) * rot(1, -5) * rot(0, 12);
    EXPECT_TRUE(pose.rotations[1].isApprox(rootR * c * m * c.transpose(), 1e-6));
    EXPECT_TRUE(pose.positions[0].isApprox(Eigen::Vector3d(0, 10, 1), 1e-12));
}

TEST(AsfAmc, RadiansAreConvertedToDegreesAtLoad)
{
    std::string asfText = readFile(tiny("tiny.asf"));
    asfText.replace(asfText.find("angle deg"), 9, "angle rad");
    asfText.replace(asfText.find("axis 0 0 20 XYZ"), 15, "axis 0 0 0.5 XYZ");
    const AsfSkeleton asf = parseAsf(asfText, "rad.asf");
    EXPECT_FALSE(asf.degrees);
    EXPECT_TRUE(asf.skeleton.axes[1].isApprox(
        Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12));
    const Clip clip = parseAmc(
        "1\nroot 1 2 3 0.5 0 0\nlfemur 1 0 0\nltibia 0\nlowerback 0 0 0\n", "rad.amc", asf);
    EXPECT_FLOAT_EQ(clip.motion.values(0, 0), 1.0f); // translations untouched
    EXPECT_NEAR(clip.motion.values(0, 5), 0.5 * 180 / kPi, 1e-4);
    EXPECT_NEAR(clip.motion.values(0, 8), 180 / kPi, 1e-4);
}

TEST(AsfAmc, AxisOrderZyxReversesTheComposition)
{
    std::string asfText = readFile(tiny("tiny.asf"));
    asfText.replace(asfText.find("axis 0 0 20 XYZ"), 15, "axis 10 0 20 ZYX");
    const AsfSkeleton asf = parseAsf(asfText, "zyx.asf");
    EXPECT_EQ(asf.skeleton.channels[1],
        (std::vector<Channel> { Channel::Xrotation, Channel::Yrotation, Channel::Zrotation }));
    const auto rot = [](int axis, double deg) {
        return Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
    };
    // ZYX: rotate about Z first, then Y, then X: C = Rx(10)·Ry(0)·Rz(20).
    EXPECT_TRUE(asf.skeleton.axes[1].isApprox(rot(0, 10) * rot(2, 20), 1e-12));
    const Clip clip = parseAmc(
        "1\nroot 0 0 0 0 0 0\nlfemur 12 -5 7\nltibia 0\nlowerback 0 0 0\n", "zyx.amc", asf);
    const Pose pose = poseAt(clip, 0);
    const Eigen::Matrix3d c = rot(0, 10) * rot(2, 20);
    const Eigen::Matrix3d m = rot(0, 12) * rot(1, -5) * rot(2, 7);
    EXPECT_TRUE(pose.rotations[1].isApprox(c * m * c.transpose(), 1e-6));
}

TEST(AsfAmc, TranslationDofsOnBonesAreIgnoredWithAWarning)
{
    std::string asfText = readFile(tiny("tiny.asf"));
    asfText.replace(asfText.find("dof rx\n"), 7, "dof tx rx l\n");
    const AsfSkeleton asf = parseAsf(asfText, "t.asf");
    ASSERT_FALSE(asf.warnings.empty());
    EXPECT_EQ(asf.warnings[0].code, "asf-dof-ignored");
    EXPECT_EQ(asf.skeleton.channels[2], (std::vector<Channel> { Channel::Xrotation }));
    const Clip clip = parseAmc(
        "1\nroot 0 0 0 0 0 0\nlfemur 0 0 0\nltibia 5 33 7\nlowerback 0 0 0\n", "t.amc", asf);
    EXPECT_FLOAT_EQ(clip.motion.values(0, 9), 33.0f);
}

TEST(AsfAmc, FindAsfForPrefersTheSubjectFileThenTheOnlyOne)
{
    namespace fs = std::filesystem;
    const fs::path dir
        = fs::temp_directory_path() / ("keypose_findasf_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const auto touch = [&](const char* n) { std::ofstream(dir / n) << "x"; };
    touch("07_02.amc");
    EXPECT_THROW(findAsfFor((dir / "07_02.amc").string()), ParseError);
    touch("other.asf");
    EXPECT_EQ(fs::path(findAsfFor((dir / "07_02.amc").string())).filename(), "other.asf");
    touch("more.asf");
    try {
        findAsfFor((dir / "07_02.amc").string());
        ADD_FAILURE();
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("07_02.amc"), std::string::npos);
        EXPECT_NE(e.message().find("07.asf"), std::string::npos);
    }
    touch("07.asf");
    EXPECT_EQ(fs::path(findAsfFor((dir / "07_02.amc").string())).filename(), "07.asf");
    fs::remove_all(dir);
}

// The same CMU trial, 07_02, from the CMU originals and from the cgspeed Daz-friendly BVH
// (whose frame 0 is an inserted T-pose: BVH frame k+1 <-> AMC frame k).
TEST(AsfAmc, SameTrialFromAsfAmcAndBvhHasTheSameTrajectories)
{
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07.asf", asfPath);
    KEYPOSE_REQUIRE_MOCAP("asf-amc/07_02.amc", amcPath);
    KEYPOSE_REQUIRE_MOCAP("bvh/07_02.bvh", bvhPath);
    const Clip amc = loadAsfAmc(asfPath.string(), amcPath.string());
    const Clip bvh = loadBvh(bvhPath.string());
    ASSERT_EQ(amc.motion.frameCount(), 329);
    ASSERT_EQ(bvh.motion.frameCount(), 330);
    const std::vector<std::pair<const char*, const char*>> pairs = { { "lhumerus", "lShldr" },
        { "rhumerus", "rShldr" }, { "lradius", "lForeArm" }, { "rradius", "rForeArm" },
        { "lwrist", "lHand" }, { "rwrist", "rHand" }, { "ltibia", "lShin" }, { "rtibia", "rShin" },
        { "lfoot", "lFoot" }, { "rfoot", "rFoot" }, { "lfemur", "lThigh" }, { "rfemur", "rThigh" },
        { "head", "head" } };
    std::vector<int> ja, jb;
    for (const auto& [a, b] : pairs) {
        ja.push_back(amc.skeleton.find(a));
        jb.push_back(bvh.skeleton.find(b));
        ASSERT_GE(ja.back(), 0) << a;
        ASSERT_GE(jb.back(), 0) << b;
    }
    // Joint positions in each clip's root frame, centred per frame on the joints' mean. The BVH
    // blends out of its T-pose over its first frames (bvh.py detect_leadin), so AMC frames 0-4
    // are left out.
    const int skip = 5, n = 329 - skip, m = static_cast<int>(pairs.size());
    Eigen::Matrix3Xd A(3, n * m), B(3, n * m);
    Pose pa, pb;
    for (int k = 0; k < n; ++k) {
        computePose(amc.skeleton, amc.motion.values.row(skip + k).data(), pa);
        computePose(bvh.skeleton, bvh.motion.values.row(skip + k + 1).data(), pb);
        Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
        for (int i = 0; i < m; ++i) {
            ca += pa.positions[ja[i]] / m;
            cb += pb.positions[jb[i]] / m;
        }
        for (int i = 0; i < m; ++i) {
            A.col(k * m + i) = pa.rotations[0].transpose() * (pa.positions[ja[i]] - ca);
            B.col(k * m + i) = pb.rotations[0].transpose() * (pb.positions[jb[i]] - cb);
        }
    }
    // The Daz conversion retargets onto a figure with other proportions, a constant offset per
    // joint in the root frame; remove each joint's mean so the trajectories themselves compare.
    for (int i = 0; i < m; ++i) {
        Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
        for (int k = 0; k < n; ++k) {
            ma += A.col(k * m + i) / n;
            mb += B.col(k * m + i) / n;
        }
        for (int k = 0; k < n; ++k) {
            A.col(k * m + i) -= ma;
            B.col(k * m + i) -= mb;
        }
    }
    // One global rotation and scale (the two skeletons' root frames and units differ): Procrustes.
    const Eigen::Matrix3d h = B * A.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
    const double scale = (svd.singularValues().asDiagonal() * d).trace() / A.squaredNorm();
    const Eigen::Matrix3Xd diff = B - scale * r * A;
    const double rms = std::sqrt(diff.squaredNorm() / (n * m));
    // Body height of the BVH rest pose (head to foot) as the yardstick.
    const Pose rest = restPose(bvh.skeleton);
    double lo = 1e300, hi = -1e300;
    for (const auto& p : rest.positions) {
        lo = std::min(lo, p.y());
        hi = std::max(hi, p.y());
    }
    const double height = hi - lo;
    const double relative = rms / height;
    RecordProperty("rms_over_height", std::to_string(relative));
    RecordProperty("scale_bvh_per_asf", std::to_string(scale));
    std::cout << "07_02 ASF/AMC vs BVH: scale " << scale << ", RMS " << rms << " = "
              << 100 * relative << "% of height " << height << "\n";
    // Measured 1.69% of body height (scale 5.35 BVH units per ASF unit), the Daz figure's
    // other proportions (wrists worst, ~3.5%); the tolerance sits just above.
    EXPECT_LT(relative, 0.02);
    EXPECT_GT(scale, 4.5);
    EXPECT_LT(scale, 6.5);
}

} // namespace
} // namespace keypose
