// FBX round trip through a real exporter: Debian's Blender imports shared CMU BVH walks and
// exports them as FBX (tests/scripts/bvh_to_fbx_blender.py, in a temporary folder); the FBX read
// here gives the BVH's frames and rate, the same joint positions (within 1e-4 body heights, at
// Blender's scale: 1 BVH unit = 1 Blender metre = 100 FBX centimetres) and the same keyposes
// (within 2 frames), and the BVH and the FBX align keypose to keypose. Label "blender"; under CI=true a missing Blender or clip is a failure.
#include "core/formats/bvh.h"
#include "core/formats/fbx.h"
#include "core/keypose/alignment.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "core/kinematics/pose_features.h"
#include "tests/core/test_support.h"

#include <cstdlib>
#include <iostream>

namespace keypose {
namespace {

namespace fs = std::filesystem;

bool haveBlender()
{
    return std::system("command -v blender >/dev/null 2>&1") == 0;
}

TEST(FbxBlender, CmuWalksGiveTheBvhsPositionsAndKeyposes)
{
    const std::vector<std::string> clips { "07_01", "08_01", "02_01" };
    for (const std::string& c : clips)
        if (!fs::exists(test::mocapDir() / "bvh" / (c + ".bvh"))) {
            if (test::inCi())
                FAIL() << "missing " << c << ".bvh under " << test::mocapDir() << " (CI=true)";
            GTEST_SKIP() << "missing " << c << ".bvh";
        }
    if (!haveBlender()) {
        if (test::inCi())
            FAIL() << "blender is not installed (script/bootstrap installs it; CI=true)";
        GTEST_SKIP() << "blender is not installed";
    }
    test::TempDir dir;
    std::string command = "cd '" + dir.path.string()
        + "' && blender -b --factory-startup --python-exit-code 1 --python '" KEYPOSE_TEST_SCRIPTS_DIR
          "/bvh_to_fbx_blender.py' --";
    for (const std::string& c : clips)
        command += " '" + (test::mocapDir() / "bvh" / (c + ".bvh")).string() + "' '"
            + (dir.path / (c + ".fbx")).string() + "'";
    command += " > '" + (dir.path / "blender.log").string() + "' 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << test::readFile(dir.path / "blender.log");

    for (const std::string& c : clips) {
        SCOPED_TRACE(c);
        const Clip bvh = loadBvh((test::mocapDir() / "bvh" / (c + ".bvh")).string());
        const Clip fbx = loadFbx((dir.path / (c + ".fbx")).string());
        ASSERT_EQ(fbx.motion.frameCount(), bvh.motion.frameCount());
        EXPECT_NEAR(fbx.motion.fps(), bvh.motion.fps(), 1e-3);
        EXPECT_NEAR(fbx.lengthUnitToMetres, 0.01, 1e-12); // Blender writes centimetres

        // Joints by name: BVH End Sites "<parent>_End" are Blender's leaf bones "<parent>_end".
        const RoleMap roles = findRoles(bvh.skeleton);
        const double height = restBodyHeight(bvh.skeleton, roles);
        ASSERT_GT(height, 0);
        std::vector<int> match(static_cast<std::size_t>(bvh.skeleton.jointCount()), -1);
        for (int j = 0; j < bvh.skeleton.jointCount(); ++j) {
            std::string name = bvh.skeleton.names[static_cast<std::size_t>(j)];
            if (bvh.skeleton.endSite[static_cast<std::size_t>(j)])
                name = name.substr(0, name.size() - 4) + "_end";
            match[static_cast<std::size_t>(j)] = fbx.skeleton.find(name);
            EXPECT_GE(match[static_cast<std::size_t>(j)], 0) << name;
        }
        double worst = 0;
        Pose pb, pf;
        for (int f = 0; f < bvh.motion.frameCount(); ++f) {
            computePose(bvh.skeleton, bvh.motion.values.row(f).data(), pb);
            computePose(fbx.skeleton, fbx.motion.values.row(f).data(), pf);
            for (std::size_t j = 0; j < match.size(); ++j)
                if (match[j] >= 0)
                    worst = std::max(worst,
                        (pf.positions[static_cast<std::size_t>(match[j])] / 100.0 - pb.positions[j]).norm()
                            / height);
        }
        EXPECT_LT(worst, 1e-4) << "largest joint position difference, body heights";

        const Analysis a = analyze(bvh, Params {});
        const Analysis b = analyze(fbx, Params {});
        ASSERT_EQ(b.keyposes.size(), a.keyposes.size());
        int shift = 0;
        for (std::size_t k = 0; k < a.keyposes.size(); ++k) {
            EXPECT_LE(std::abs(a.keyposes[k] - b.keyposes[k]), 2) << "keypose " << k;
            shift = std::max(shift, std::abs(a.keyposes[k] - b.keyposes[k]));
        }
        // Aligned on their keyposes (issue 19), across the two formats: one to one, each keypose
        // with its twin, at a pose distance of the positions' difference (~0).
        const Alignment al = alignClips({ alignedClip(bvh, a.roles, a.keyposes),
            alignedClip(fbx, b.roles, b.keyposes) });
        EXPECT_EQ(al.matched, int(a.keyposes.size()));
        ASSERT_EQ(al.rows.size(), a.keyposes.size());
        for (std::size_t k = 0; k < al.rows.size(); ++k) {
            EXPECT_EQ(al.rows[k][0], a.keyposes[k]);
            EXPECT_EQ(al.rows[k][1], b.keyposes[k]);
        }
        EXPECT_LT(al.meanDistance, 0.01);
        std::cout << c << ": " << bvh.motion.frameCount() << " frames, largest position difference "
                  << worst << " body heights, " << a.keyposes.size()
                  << " keyposes, largest shift " << shift << " frames\n";
    }
}

} // namespace
} // namespace keypose
