// The generated demo library (core/demo, issue 21): every clip written, read back through the
// real readers and analysed; and the motion measured as a person would judge it — planted feet
// that do not slide, knees and elbows inside their range, limbs that do not pass through the
// body — with forward kinematics on the clips as drawn (upright), in metres.
#include "core/demo/demo_library.h"
#include "core/evaluation/truth.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "core/kinematics/upright.h"
#include "tests/core/test_support.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <set>
#include <unistd.h>

namespace keypose {
namespace {

namespace fs = std::filesystem;
using V = Eigen::Vector3d;

using test::TempDir;

const std::vector<demo::DemoClip>& clips()
{
    static const std::vector<demo::DemoClip> all = demo::makeDemoClips();
    return all;
}

// World positions of every frame in metres, the clip stood upright (+Y) as every view draws it.
std::vector<std::vector<V>> positions(const Clip& generated)
{
    const Clip clip = uprightForDrawing(generated);
    std::vector<std::vector<V>> out(clip.motion.frameCount());
    Pose pose;
    for (int f = 0; f < clip.motion.frameCount(); ++f) {
        computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
        for (const V& p : pose.positions)
            out[f].push_back(p * generated.lengthUnitToMetres);
    }
    return out;
}

// The feet: the ankles of a human rig, the paws of the four-legged one.
std::vector<int> feet(const demo::DemoClip& d)
{
    std::vector<int> j;
    if (d.layout == "four-legged") {
        for (int k = 0; k < d.clip.skeleton.jointCount(); ++k)
            if (!d.clip.skeleton.endSite[k]
                && d.clip.skeleton.names[k].find("_paw_") != std::string::npos)
                j.push_back(k);
        return j;
    }
    const RoleMap roles = findRoles(d.clip.skeleton);
    return { roles.joints[int(Role::LAnkle)], roles.joints[int(Role::RAnkle)] };
}

double segmentDistance(const V& p0, const V& p1, const V& q0, const V& q1)
{
    // Closest points of two segments (sampled finely: exact enough at 1 mm for these lengths).
    double best = 1e9;
    for (int i = 0; i <= 20; ++i) {
        const V p = p0 + (p1 - p0) * (i / 20.0);
        const V d = q1 - q0;
        const double t = std::clamp((p - q0).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
        best = std::min(best, (p - (q0 + t * d)).norm());
    }
    return best;
}

TEST(DemoLibrary, HasTheClipsTheIssueAsksFor)
{
    ASSERT_GE(clips().size(), 20u);
    std::set<std::string> layouts, categories, files;
    int amc = 0;
    for (const auto& d : clips()) {
        layouts.insert(d.layout);
        categories.insert(d.truth.category);
        files.insert(d.file);
        amc += d.file.ends_with(".amc");
        EXPECT_GE(d.truth.frames.size(), 3u) << d.file;
        EXPECT_TRUE(std::is_sorted(d.truth.frames.begin(), d.truth.frames.end())) << d.file;
        EXPECT_LT(d.truth.frames.back(), d.clip.motion.frameCount()) << d.file;
        EXPECT_TRUE(d.clip.motion.values.allFinite()) << d.file;
    }
    EXPECT_EQ(amc, 1);
    EXPECT_EQ(layouts, (std::set<std::string> { "cmu", "cmu-asf", "four-legged", "mixamo" }));
    for (const char* c : { "walk", "punch", "jump", "wave", "turn", "sit-to-stand", "idle" })
        EXPECT_TRUE(categories.count(c)) << c;
    for (const char* f : { "walk_slow.bvh", "walk.bvh", "walk_fast.bvh", "sneak.bvh", "run.bvh",
             "punches_mirrored.bvh", "walk_z_up.bvh", "walk_x100.bvh", "tpose_punches.bvh",
             "start_walk_stop.bvh" })
        EXPECT_TRUE(files.count(f)) << f;
}

// Written to disk, each clip reads back through loadClip to the same skeleton and values, its
// truth file reads back to the same truth, and the clip analyses with keyposes.
TEST(DemoLibrary, EveryClipLoadsThroughTheReadersAndAnalyses)
{
    TempDir tmp;
    ASSERT_EQ(demo::writeDemoLibrary(tmp.path.string()), static_cast<int>(clips().size()));
    for (const auto& d : clips()) {
        SCOPED_TRACE(d.file);
        const std::string path = (tmp.path / d.file).string();
        const Clip loaded = loadClip(path);
        ASSERT_EQ(loaded.motion.frameCount(), d.clip.motion.frameCount());
        ASSERT_EQ(loaded.skeleton.channelCount(), d.clip.skeleton.channelCount());
        EXPECT_EQ(loaded.skeleton.names.size(), d.clip.skeleton.names.size());
        EXPECT_NEAR(loaded.motion.fps(), d.clip.motion.fps(), 1e-3);
        // Same poses: joint positions within 0.1 mm over every 10th frame.
        Pose a, b;
        double worst = 0;
        for (int f = 0; f < loaded.motion.frameCount(); f += 10) {
            computePose(loaded.skeleton, loaded.motion.values.row(f).data(), a);
            computePose(d.clip.skeleton, d.clip.motion.values.row(f).data(), b);
            for (std::size_t j = 0; j < a.positions.size(); ++j)
                worst = std::max(worst, (a.positions[j] - b.positions[j]).norm());
        }
        EXPECT_LT(worst * d.clip.lengthUnitToMetres, 1e-4);
        const GroundTruth truth = loadTruth(truthPathFor(path));
        EXPECT_EQ(truth.frames, d.truth.frames);
        EXPECT_EQ(truth.category, d.truth.category);
        const Analysis analysis = analyze(loaded);
        EXPECT_GE(analysis.keyposes.size(), 2u);
    }
}

// Planted feet: over every run of frames where a foot is on the ground (within 1 mm of its
// lowest height in the clip), its horizontal position moves at most 2 cm. (Measured: at most
// 6 mm, turns.bvh — the first and last millimetre of a step's lift; 0 while truly planted.)
TEST(DemoLibrary, PlantedFeetSlideAtMostTwoCentimetres)
{
    for (const auto& d : clips()) {
        SCOPED_TRACE(d.file);
        const auto pos = positions(d.clip);
        for (int foot : feet(d)) {
            ASSERT_GE(foot, 0);
            double ground = 1e9;
            for (const auto& frame : pos)
                ground = std::min(ground, frame[foot].y());
            int contact = 0;
            double worst = 0;
            V start;
            bool down = false;
            for (const auto& frame : pos) {
                const V p = frame[foot];
                if (p.y() <= ground + 0.001) {
                    ++contact;
                    if (!down)
                        start = p;
                    down = true;
                    worst = std::max(worst, std::hypot(p.x() - start.x(), p.z() - start.z()));
                } else {
                    down = false;
                }
            }
            EXPECT_GT(contact, static_cast<int>(pos.size()) / 5) << "foot " << foot;
            EXPECT_LE(worst, 0.02) << "foot " << foot;
        }
    }
}

// Knees and elbows bend within 0°–150°, and knees bend forwards (never hyperextended
// backwards): the knee lies ahead of the hip–ankle line, in the direction the pelvis faces.
TEST(DemoLibrary, KneesAndElbowsStayWithinTheirRange)
{
    for (const auto& d : clips()) {
        if (d.layout == "four-legged")
            continue;
        SCOPED_TRACE(d.file);
        const RoleMap roles = findRoles(d.clip.skeleton);
        ASSERT_FALSE(roles.generic);
        const Clip upright = uprightForDrawing(d.clip);
        const auto pos = positions(d.clip);
        auto j = [&](Role r) { return roles.joints[int(r)]; };
        double maxKnee = 0, maxElbow = 0, worstBackward = 0;
        Pose pose;
        for (std::size_t f = 0; f < pos.size(); ++f) {
            computePose(upright.skeleton, upright.motion.values.row(f).data(), pose);
            const V forward = pose.rotations[roles.pelvis] * V::UnitZ();
            for (auto [knee, ankle] : { std::pair { Role::LKnee, Role::LAnkle },
                     std::pair { Role::RKnee, Role::RAnkle } }) {
                const V k = pos[f][j(knee)], a = pos[f][j(ankle)];
                const V h = pos[f][upright.skeleton.parents[j(knee)]];
                const double flex = std::acos(
                    std::clamp((k - h).normalized().dot((a - k).normalized()), -1.0, 1.0));
                maxKnee = std::max(maxKnee, flex);
                const V line = (a - h).normalized();
                const V off = (k - h) - (k - h).dot(line) * line;
                V flat = forward;
                flat.y() = 0;
                worstBackward = std::max(worstBackward, -off.dot(flat.normalized()));
            }
            for (auto [shoulder, elbow, wrist] :
                { std::tuple { Role::LShoulder, Role::LElbow, Role::LWrist },
                    std::tuple { Role::RShoulder, Role::RElbow, Role::RWrist } }) {
                const V s = pos[f][j(shoulder)], e = pos[f][j(elbow)], w = pos[f][j(wrist)];
                maxElbow = std::max(maxElbow,
                    std::acos(
                        std::clamp((e - s).normalized().dot((w - e).normalized()), -1.0, 1.0)));
            }
        }
        EXPECT_LE(maxKnee * 180 / 3.14159265, 150.0);
        EXPECT_LE(maxElbow * 180 / 3.14159265, 150.0);
        EXPECT_LE(worstBackward, 0.005); // metres behind the hip–ankle line
    }
}

// Limbs as capsules (forearm 3.5 cm, thigh 7 cm, shin 5 cm, torso 12 cm in radius): forearms
// stay out of the torso and the thighs, shins out of each other.
TEST(DemoLibrary, LimbsDoNotPassThroughTheBody)
{
    for (const auto& d : clips()) {
        if (d.layout == "four-legged")
            continue;
        SCOPED_TRACE(d.file);
        const RoleMap roles = findRoles(d.clip.skeleton);
        const auto pos = positions(d.clip);
        auto j = [&](Role r) { return roles.joints[int(r)]; };
        const int lHip = d.clip.skeleton.parents[j(Role::LKnee)];
        const int rHip = d.clip.skeleton.parents[j(Role::RKnee)];
        double torso = 1e9, thigh = 1e9, shins = 1e9;
        for (const auto& p : pos) {
            for (auto [e, w] : { std::pair { Role::LElbow, Role::LWrist },
                     std::pair { Role::RElbow, Role::RWrist } }) {
                torso = std::min(
                    torso, segmentDistance(p[j(e)], p[j(w)], p[roles.pelvis], p[j(Role::Neck)]));
                for (auto [hip, knee] :
                    { std::pair { lHip, j(Role::LKnee) }, std::pair { rHip, j(Role::RKnee) } })
                    thigh = std::min(thigh, segmentDistance(p[j(e)], p[j(w)], p[hip], p[knee]));
            }
            shins = std::min(shins,
                segmentDistance(
                    p[j(Role::LKnee)], p[j(Role::LAnkle)], p[j(Role::RKnee)], p[j(Role::RAnkle)]));
        }
        EXPECT_GE(torso, 0.12 + 0.035);
        EXPECT_GE(thigh, 0.07 + 0.035);
        EXPECT_GE(shins, 0.05 + 0.05);
    }
}

// The truth is where the generator says the motion is: at a heel strike one foot has just come
// down (on the ground now, ≥ 1 cm up 0.15 s before); at a key-framed clip's truth frame every
// joint is nearly at rest (speed relative to the root under 5 % of the clip's 95th percentile).
TEST(DemoLibrary, TruthFramesAreWhereTheMotionSaysTheyAre)
{
    for (const auto& d : clips()) {
        SCOPED_TRACE(d.file);
        const auto pos = positions(d.clip);
        const int n = static_cast<int>(pos.size());
        if (d.truth.category == "walk") {
            const int back = static_cast<int>(std::lround(0.15 * d.clip.motion.fps()));
            const std::vector<int> fs = feet(d);
            std::vector<double> ground;
            for (int foot : fs) {
                double g = 1e9;
                for (const auto& frame : pos)
                    g = std::min(g, frame[foot].y());
                ground.push_back(g);
            }
            for (int f : d.truth.frames) {
                bool struck = false;
                for (std::size_t k = 0; k < fs.size(); ++k)
                    struck |= pos[f][fs[k]].y() <= ground[k] + 0.003 && f >= back
                        && pos[f - back][fs[k]].y() >= ground[k] + 0.01;
                EXPECT_TRUE(struck) << "frame " << f;
            }
            continue;
        }
        const int root = 0;
        auto speed = [&](int f) {
            double s = 0;
            for (std::size_t j = 0; j < pos[f].size(); ++j)
                s += ((pos[f + 1][j] - pos[f + 1][root]) - (pos[f][j] - pos[f][root])).norm();
            return s;
        };
        std::vector<double> all;
        for (int f = 0; f + 1 < n; ++f)
            all.push_back(speed(f));
        std::vector<double> sorted = all;
        std::sort(sorted.begin(), sorted.end());
        const double high = sorted[sorted.size() * 95 / 100];
        for (int f : d.truth.frames) {
            const double at = std::min(speed(std::max(0, f - 1)), speed(std::min(f, n - 2)));
            EXPECT_LE(at, 0.05 * high) << "frame " << f;
        }
    }
}

// The copies are exact: the mirror image swaps left and right (x → −x); the Z-up copy stands up
// to the same positions; the ×100 copy is the walk with every length × 100.
TEST(DemoLibrary, CopiesAreExactTransformsOfTheirOriginals)
{
    auto find = [](const std::string& f) -> const demo::DemoClip& {
        for (const auto& d : clips())
            if (d.file == f)
                return d;
        throw std::runtime_error(f);
    };
    const auto& punches = find("punches.bvh");
    const auto& mirrored = find("punches_mirrored.bvh");
    const auto a = positions(punches.clip), b = positions(mirrored.clip);
    const int lHand = punches.clip.skeleton.find("LeftHand");
    const int rHand = punches.clip.skeleton.find("RightHand");
    for (std::size_t f = 0; f < a.size(); f += 7) {
        EXPECT_NEAR(b[f][lHand].x(), -a[f][rHand].x(), 1e-4);
        EXPECT_NEAR(b[f][lHand].y(), a[f][rHand].y(), 1e-4);
        EXPECT_NEAR(b[f][lHand].z(), a[f][rHand].z(), 1e-4);
    }
    const auto walk = positions(find("walk.bvh").clip);
    const auto zUp = positions(find("walk_z_up.bvh").clip);
    const auto x100 = positions(find("walk_x100.bvh").clip);
    // The Z-up copy's rest pose is Z-up: its head is above its feet along Z.
    const Pose rest = restPose(find("walk_z_up.bvh").clip.skeleton);
    const int head = find("walk_z_up.bvh").clip.skeleton.find("Head");
    EXPECT_GT(rest.positions[head].z(), 5.0); // 9.4 units above the hips
    EXPECT_NEAR(rest.positions[head].y(), 0.0, 1.0);
    double worstUp = 0, worstScale = 0;
    for (std::size_t f = 0; f < walk.size(); f += 5)
        for (std::size_t j = 0; j < walk[f].size(); ++j) {
            worstScale = std::max(worstScale, (x100[f][j] - walk[f][j]).norm());
            // Upright turns +Z to +Y by a quarter turn about X, which way round the walker then
            // faces is its choice: compare heights, which do not depend on it.
            worstUp = std::max(worstUp, std::abs(zUp[f][j].y() - walk[f][j].y()));
        }
    EXPECT_LT(worstUp, 1e-4);
    EXPECT_LT(worstScale, 1e-4);
}

TEST(DemoLibrary, ItIsRewrittenWhenMissingOrOfAnotherVersion)
{
    TempDir tmp;
    const std::string dir = (tmp.path / "demo-library").string();
    EXPECT_FALSE(demo::isCurrentDemoLibrary(dir));
    EXPECT_TRUE(demo::ensureDemoLibrary(dir));
    EXPECT_TRUE(demo::isCurrentDemoLibrary(dir));
    EXPECT_TRUE(demo::isDemoLibrary(dir));
    EXPECT_FALSE(demo::ensureDemoLibrary(dir)); // current: left alone
    // Any clip, truth or skeleton file missing: rewritten.
    for (const char* f : { "wave.bvh", "jumps.bvh.truth.json", "cmu.asf" }) {
        fs::remove(fs::path(dir) / f);
        EXPECT_FALSE(demo::isCurrentDemoLibrary(dir)) << f;
        EXPECT_TRUE(demo::ensureDemoLibrary(dir)) << f;
        EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
    }
    // README.txt lists every clip.
    std::ifstream readme(fs::path(dir) / "README.txt");
    const std::string text((std::istreambuf_iterator<char>(readme)), {});
    for (const auto& d : clips())
        EXPECT_NE(text.find("\n" + d.file + "  "), std::string::npos) << d.file;
    {
        std::ofstream old(fs::path(dir) / "README.txt");
        old << "Keypose demo library, generator version 0\n";
    }
    EXPECT_TRUE(demo::isDemoLibrary(dir));
    EXPECT_FALSE(demo::isCurrentDemoLibrary(dir));
    EXPECT_TRUE(demo::ensureDemoLibrary(dir));
    EXPECT_TRUE(demo::isCurrentDemoLibrary(dir));
    EXPECT_FALSE(demo::isDemoLibrary(tmp.path.string()));
}

} // namespace
} // namespace keypose
