// FBX reader: every shared file in ../shared/formats/fbx opens with the bones, frames and rate
// of its SOURCES.md; the ASCII and binary HumanIK scenes give one skeleton; the rotation-order
// scene's world rotations match a matrix composed from each node's name; the pivot scene's
// origin follows the hand-worked circle about its pivot; takes are chosen by name, index or
// curves (a Mixamo-like file made here); broken variants made here are refused.
#include "core/formats/clip_loader.h"
#include "core/formats/fbx.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/core/test_support.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

namespace keypose {
namespace {

namespace fs = std::filesystem;

// ../shared/formats/fbx: beside the mocap folder.
fs::path formatsDir()
{
    return (test::mocapDir() / ".." / "formats" / "fbx").lexically_normal();
}

#define REQUIRE_FBX(relative, var)                                                                 \
    const fs::path var = formatsDir() / (relative);                                                \
    if (!fs::exists(var)) {                                                                        \
        if (test::inCi())                                                                          \
            FAIL() << "missing " << var << " (CI=true: the data folder is required)";              \
        GTEST_SKIP() << "missing " << var;                                                         \
    }

struct Expected {
    const char* file;
    int bones;       // models with a bone type (LimbNode); for bone-less scenes, the models
    bool animated;
    const char* take;
    int frames;      // duration x rate + 1 (SOURCES.md)
    double fps;
};

// From ../shared/formats/SOURCES.md (its "contents" column), not from this reader.
const Expected kExpected[] = {
    { "ufbx_blender_293_barbarian_7400_binary.fbx", 30, true, "Armature|idle", 63, 24 },
    { "ufbx_maya_kenney_character_7700_binary.fbx", 58, true, "Take 001", 21, 24 },
    { "ufbx_maya_human_ik_7400_ascii.fbx", 62, false, "", 1, 24 },
    { "ufbx_maya_human_ik_7400_binary.fbx", 62, false, "", 1, 24 },
    { "ufbx_maya_rotation_order_7500_ascii.fbx", 6, false, "", 1, 24 },
    { "ufbx_max_transformed_skin_6100_ascii.fbx", 5, true, "Take 001", 101, 30 },
    { "ufbx_maya_anim_pivot_rotate_7700_ascii.fbx", 1, true, "Take 001", 21, 24 },
    { "assimp_huesitos.fbx", 11, true, "Armature|Action", 40, 25 },
    { "assimp_animation_with_skeleton.fbx", 16, true, "Armature|ArmatureAction", 21, 24 },
};

TEST(Fbx, EverySharedFileOpensWithTheCountsOfSourcesMd)
{
    for (const Expected& e : kExpected) {
        SCOPED_TRACE(e.file);
        REQUIRE_FBX(e.file, path);
        const Clip clip = loadClip(path.string());
        EXPECT_EQ(clip.format, ClipFormat::Fbx);
        EXPECT_EQ(clip.motion.frameCount(), e.frames);
        EXPECT_NEAR(clip.motion.fps(), e.fps, 1e-9);
        // Joints: the bones, plus a joint "root" when they hang from several top nodes.
        const bool synthetic = clip.skeleton.names[0] == "root" && clip.skeleton.channels[0].size() == 3;
        int roots = 0;
        for (int p : clip.skeleton.parents)
            roots += p < 0;
        EXPECT_EQ(roots, 1);
        EXPECT_EQ(clip.skeleton.jointCount(), e.bones + (synthetic ? 1 : 0));
        const std::vector<FbxNodeWorld> nodes
            = fbxWorldTransforms(test::readFile(path), path.string(), 0);
        int typed = 0;
        for (const FbxNodeWorld& n : nodes)
            typed += n.type == "LimbNode" || n.type == "Limb" || n.type == "Root";
        if (e.bones > 6)
            EXPECT_EQ(typed, e.bones);
        const std::vector<FbxTake> takes = fbxTakes(path.string());
        ASSERT_FALSE(takes.empty());
        if (e.animated) {
            EXPECT_EQ(takes[0].name, e.take);
            EXPECT_TRUE(takes[0].animated);
            EXPECT_EQ(takes[0].frames, e.frames);
            EXPECT_TRUE(std::none_of(clip.warnings.begin(), clip.warnings.end(),
                [](const Warning& w) { return w.code == "fbx-no-animation"; }));
        } else {
            EXPECT_FALSE(takes[0].animated);
            EXPECT_TRUE(std::any_of(clip.warnings.begin(), clip.warnings.end(),
                [](const Warning& w) { return w.code == "fbx-no-animation"; }));
        }
        // Clip ▸ Info facts: the format line names the version the file's header gives.
        ASSERT_FALSE(clip.facts.empty());
        const std::string version = std::string(e.file).substr(std::string(e.file).find("_7") != std::string::npos
                ? std::string(e.file).find("_7") + 1
                : std::string(e.file).find("_6") + 1,
            4);
        if (std::string(e.file).rfind("ufbx_", 0) == 0)
            EXPECT_NE(clip.facts[0].second.find(version), std::string::npos) << clip.facts[0].second;
        // FK of every frame stays finite.
        for (int f = 0; f < clip.motion.frameCount(); ++f)
            for (const Eigen::Vector3d& p : poseAt(clip, f).positions)
                ASSERT_TRUE(p.allFinite());
    }
}

TEST(Fbx, AsciiAndBinaryHumanIkGiveTheSameSkeleton)
{
    REQUIRE_FBX("ufbx_maya_human_ik_7400_ascii.fbx", ascii);
    REQUIRE_FBX("ufbx_maya_human_ik_7400_binary.fbx", binary);
    const Clip a = loadClip(ascii.string());
    const Clip b = loadClip(binary.string());
    ASSERT_EQ(a.skeleton.jointCount(), b.skeleton.jointCount());
    EXPECT_EQ(a.skeleton.names, b.skeleton.names);
    EXPECT_EQ(a.skeleton.parents, b.skeleton.parents);
    for (int j = 0; j < a.skeleton.jointCount(); ++j)
        EXPECT_LT((a.skeleton.offsets[j] - b.skeleton.offsets[j]).norm(), 1e-5) << a.skeleton.names[j];
    // Units: UnitScaleFactor 100 (metres). Hips: Lcl Translation y 99.9999923706055 under
    // Character1_Reference's scale 0.01 (Hips' InheritType 2 keeps the parent's scale for its
    // translation), so 1.0 m up; the head at 1.65 m makes a person, not 100 m or 1 cm.
    EXPECT_NEAR(a.lengthUnitToMetres, 1.0, 1e-12);
    const Pose rest = restPose(a.skeleton);
    const int hips = a.skeleton.find("Character1_Hips");
    const int head = a.skeleton.find("Character1_Head");
    ASSERT_GE(hips, 0);
    ASSERT_GE(head, 0);
    EXPECT_NEAR(rest.positions[hips].y(), 99.9999923706055 * 0.01, 1e-9);
    EXPECT_GT(rest.positions[head].y(), 1.5);
    EXPECT_LT(rest.positions[head].y(), 1.8);
    // Pre-rotations: the world rotations of the two files agree node by node.
    const auto wa = fbxWorldTransforms(test::readFile(ascii), ascii.string(), 0);
    const auto wb = fbxWorldTransforms(test::readFile(binary), binary.string(), 0);
    ASSERT_EQ(wa.size(), wb.size());
    for (std::size_t k = 0; k < wa.size(); ++k) {
        EXPECT_EQ(wa[k].name, wb[k].name);
        EXPECT_LT((wa[k].rotation - wb[k].rotation).norm(), 1e-6) << wa[k].name;
        EXPECT_LT((wa[k].position - wb[k].position).norm(), 1e-6) << wa[k].name;
    }
}

// R for Euler angles (x, y, z) degrees turned about the axes in the order of `name` ("YZX":
// first Y, then Z, then X, each about the fixed axes): composed here letter by letter.
Eigen::Matrix3d byName(const std::string& name, const Eigen::Vector3d& deg)
{
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (char c : name) {
        const int axis = c - 'X';
        r = Eigen::AngleAxisd(deg[axis] * M_PI / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix()
            * r;
    }
    return r;
}

TEST(Fbx, RotationOrderNodesMatchAMatrixComposedFromTheirNames)
{
    REQUIRE_FBX("ufbx_maya_rotation_order_7500_ascii.fbx", path);
    const auto nodes = fbxWorldTransforms(test::readFile(path), path.string(), 0);
    // Each node is named after its RotationOrder, rotated (30, 60, 90) and moved along X
    // (-5, -3, -1, 1, 3, 5 in the file's order XYZ, YZX, ZXY, XZY, YXZ, ZYX).
    const std::map<std::string, double> x { { "XYZ", -5 }, { "YZX", -3 }, { "ZXY", -1 },
        { "XZY", 1 }, { "YXZ", 3 }, { "ZYX", 5 } };
    int seen = 0;
    for (const FbxNodeWorld& n : nodes) {
        if (!x.count(n.name))
            continue;
        ++seen;
        SCOPED_TRACE(n.name);
        const Eigen::Matrix3d expected = byName(n.name, Eigen::Vector3d(30, 60, 90));
        EXPECT_LT((n.rotation - expected).norm(), 1e-9);
        EXPECT_LT((n.position - Eigen::Vector3d(x.at(n.name), 0, 0)).norm(), 1e-9);
        // Two orders of one set of angles differ: the check can fail.
        if (n.name != "XYZ")
            EXPECT_GT((n.rotation - byName("XYZ", Eigen::Vector3d(30, 60, 90))).norm(), 0.1);
    }
    EXPECT_EQ(seen, 6);
    // The clip (rest-relative rotations) keeps the positions.
    const Clip clip = loadClip(path.string());
    const Pose pose = poseAt(clip, 0);
    for (const auto& [name, px] : x) {
        const int j = clip.skeleton.find(name);
        ASSERT_GE(j, 0) << name;
        EXPECT_NEAR(pose.positions[j].x(), px, 1e-6);
    }
}

TEST(Fbx, PivotRotationTurnsTheOriginAboutThePivot)
{
    REQUIRE_FBX("ufbx_maya_anim_pivot_rotate_7700_ascii.fbx", path);
    const Clip clip = loadClip(path.string());
    ASSERT_EQ(clip.skeleton.jointCount(), 1);
    ASSERT_EQ(clip.motion.frameCount(), 21);
    // pCube1: RotationPivot (0, 0.5, 0), Lcl Rotation X keyed linearly 0 -> 180 deg over
    // 0 -> 0.25 s (KeyAttrFlags 1028: linear). By L = Rp·R·Rp⁻¹ the origin is at
    // Rp - R·Rp = (0, 0.5 - 0.5 cos θ, -0.5 sin θ) with θ = 30° per frame at 24 fps, until 180°.
    for (int f = 0; f < clip.motion.frameCount(); ++f) {
        const double theta = std::min(180.0, 30.0 * f) * M_PI / 180.0;
        const Eigen::Vector3d expected(0, 0.5 - 0.5 * std::cos(theta), -0.5 * std::sin(theta));
        EXPECT_LT((poseAt(clip, f).positions[0] - expected).norm(), 1e-5) << "frame " << f;
    }
}

// A small FBX 7 ASCII scene: two bones, two stacks (Mixamo's layout: an empty "Take 001" first
// and the real "mixamo.com" with a curve on the second bone's X rotation).
std::string mixamoLike(const std::string& keyValues = "0,90")
{
    return R"(; FBX 7.4.0 project file
FBXHeaderExtension:  {
	FBXVersion: 7400
}
GlobalSettings:  {
	Properties70:  {
		P: "UpAxis", "int", "Integer", "",1
		P: "UnitScaleFactor", "double", "Number", "",1
		P: "TimeMode", "enum", "", "",6
	}
}
Definitions:  {
}
Objects:  {
	Model: 10, "Model::mixamorig:Hips", "LimbNode" {
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",0,100,0
		}
	}
	Model: 11, "Model::mixamorig:Spine", "LimbNode" {
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",0,10,0
		}
	}
	Model: 12, "Model::mixamorig:Head", "LimbNode" {
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",0,20,0
		}
	}
	AnimationStack: 20, "AnimStack::Take 001", "" {
		Properties70:  {
			P: "LocalStop", "KTime", "Time", "",46186158000
		}
	}
	AnimationLayer: 21, "AnimLayer::BaseLayer", "" {
	}
	AnimationStack: 30, "AnimStack::mixamo.com", "" {
		Properties70:  {
			P: "LocalStop", "KTime", "Time", "",46186158000
		}
	}
	AnimationLayer: 31, "AnimLayer::BaseLayer", "" {
	}
	AnimationCurveNode: 32, "AnimCurveNode::R", "" {
		Properties70:  {
			P: "d|X", "Number", "", "A",0
			P: "d|Y", "Number", "", "A",0
			P: "d|Z", "Number", "", "A",0
		}
	}
	AnimationCurve: 33, "AnimCurve::", "" {
		KeyTime: *2 {
			a: 0,46186158000
		}
		KeyValueFloat: *2 {
			a: )" + keyValues + R"(
		}
	}
}
Connections:  {
	C: "OO",10,0
	C: "OO",11,10
	C: "OO",12,11
	C: "OO",21,20
	C: "OO",31,30
	C: "OO",32,31
	C: "OP",32,11, "Lcl Rotation"
	C: "OP",33,32, "d|X"
}
)";
}

TEST(Fbx, TheFirstTakeWithCurvesIsReadAndTakesAreChosenByNameOrIndex)
{
    test::TempDir dir;
    const fs::path file = dir.path / "walk.fbx";
    test::writeFile(file, mixamoLike());
    const std::vector<FbxTake> takes = fbxTakes(file.string());
    ASSERT_EQ(takes.size(), 2u);
    EXPECT_EQ(takes[0].name, "Take 001");
    EXPECT_FALSE(takes[0].animated);
    EXPECT_EQ(takes[1].name, "mixamo.com");
    EXPECT_TRUE(takes[1].animated);
    EXPECT_EQ(takes[1].frames, 31); // 1 s at 30 fps (TimeMode 6)

    const Clip clip = loadClip(file.string());
    EXPECT_EQ(clip.motion.frameCount(), 31);
    EXPECT_NEAR(clip.motion.fps(), 30.0, 1e-12);
    EXPECT_EQ(clip.skeleton.jointCount(), 3);
    // Spine turns 0 -> 90 deg about X over the second (linear keys): the head, 20 up from the
    // spine, at frame 15 (45 deg) is at spine + 20 (0, cos 45, sin 45).
    const Pose mid = poseAt(clip, 15);
    const Eigen::Vector3d spine(0, 110, 0);
    EXPECT_LT((mid.positions[1] - spine).norm(), 1e-4);
    EXPECT_LT((mid.positions[2] - (spine + 20 * Eigen::Vector3d(0, std::sqrt(0.5), std::sqrt(0.5)))).norm(), 1e-3);
    const Pose last = poseAt(clip, 30);
    EXPECT_LT((last.positions[2] - (spine + Eigen::Vector3d(0, 0, 20))).norm(), 1e-3);

    const Clip byName = loadClip(file.string() + "#mixamo.com");
    EXPECT_EQ(byName.motion.frameCount(), 31);
    EXPECT_EQ(byName.path, file.string() + "#mixamo.com");
    const Clip first = loadClip(file.string() + "#0");
    EXPECT_EQ(first.motion.frameCount(), 1);
    EXPECT_TRUE(std::any_of(first.warnings.begin(), first.warnings.end(),
        [](const Warning& w) { return w.code == "fbx-no-animation"; }));
    try {
        loadClip(file.string() + "#run");
        FAIL() << "expected an error for a take that is not there";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("'mixamo.com'"), std::string::npos) << e.what();
    }
}

TEST(Fbx, AChildListedBeforeItsParentGetsTheSamePose)
{
    const std::string inOrder = mixamoLike();
    // The head's Model object moved in front of the hips'.
    std::string reordered = inOrder;
    const std::size_t head = reordered.find("\tModel: 12");
    const std::size_t stack = reordered.find("\tAnimationStack: 20");
    const std::string headText = reordered.substr(head, stack - head);
    reordered.erase(head, stack - head);
    reordered.insert(reordered.find("\tModel: 10"), headText);
    ASSERT_NE(reordered, inOrder);
    const Clip a = parseFbx(inOrder, "a.fbx");
    const Clip b = parseFbx(reordered, "b.fbx");
    ASSERT_EQ(a.skeleton.names, b.skeleton.names);
    for (int f : { 0, 15, 30 }) {
        const Pose pa = poseAt(a, f), pb = poseAt(b, f);
        for (int j = 0; j < a.skeleton.jointCount(); ++j)
            EXPECT_LT((pa.positions[j] - pb.positions[j]).norm(), 1e-9) << f << " " << j;
    }
}

// ---- Broken variants --------------------------------------------------------------------------

std::string errorOf(const std::string& bytes, const std::string& name)
{
    try {
        parseFbx(bytes, name);
    } catch (const ParseError& e) {
        return e.what();
    }
    return {};
}

// The byte of the first array property of record `record` (its type byte) whose encoding is
// `encoding`, found by scanning for the name (the record header ends in the name's length).
std::size_t arrayOf(const std::string& bytes, const std::string& record, std::uint32_t encoding)
{
    for (std::size_t at = bytes.find(record); at != std::string::npos; at = bytes.find(record, at + 1)) {
        if (at == 0 || static_cast<unsigned char>(bytes[at - 1]) != record.size())
            continue;
        const std::size_t prop = at + record.size();
        if (prop + 13 > bytes.size() || std::strchr("fdlib", bytes[prop]) == nullptr)
            continue;
        std::uint32_t enc;
        std::memcpy(&enc, bytes.data() + prop + 5, 4);
        if (enc == encoding)
            return prop;
    }
    return std::string::npos;
}

TEST(Fbx, BrokenBinaryVariantsAreRefusedWithTheByteOffset)
{
    REQUIRE_FBX("assimp_huesitos.fbx", path);
    const std::string good = test::readFile(path);
    ASSERT_TRUE(errorOf(good, "huesitos.fbx").empty());

    // Truncated: at every tenth of the file.
    for (int k = 1; k < 10; ++k) {
        const std::string e = errorOf(good.substr(0, good.size() * k / 10), "cut.fbx");
        EXPECT_NE(e.find("cut.fbx: error: byte "), std::string::npos) << k << ": " << e;
    }
    // Bad magic: read as ASCII, which it is not.
    std::string magic = good;
    magic[0] = 'X';
    EXPECT_NE(errorOf(magic, "magic.fbx").find("magic.fbx:"), std::string::npos);
    EXPECT_FALSE(errorOf(magic, "magic.fbx").empty());
    // A version outside 7000-7999.
    std::string version = good;
    const std::uint32_t v9 = 9100;
    std::memcpy(version.data() + 23, &v9, 4);
    EXPECT_NE(errorOf(version, "v.fbx").find("version"), std::string::npos);

    // Bad array length: the key times of a curve, raw or compressed, claim one more element.
    for (std::uint32_t enc : { 0u, 1u }) {
        SCOPED_TRACE(enc);
        const std::size_t at = arrayOf(good, "KeyTime", enc);
        if (at == std::string::npos) {
            ADD_FAILURE() << "no KeyTime array with encoding " << enc << " in the file";
            continue;
        }
        std::string bad = good;
        std::uint32_t count;
        std::memcpy(&count, bad.data() + at + 1, 4);
        ++count;
        std::memcpy(bad.data() + at + 1, &count, 4);
        const std::string e = errorOf(bad, "len.fbx");
        EXPECT_NE(e.find("len.fbx: error: byte " + std::to_string(at)), std::string::npos) << e;
    }
    // Bad zlib: the compressed key values' stream damaged (its header byte and the first bytes).
    {
        const std::size_t at = arrayOf(good, "KeyValueFloat", 1);
        ASSERT_NE(at, std::string::npos);
        std::string bad = good;
        for (std::size_t b = 0; b < 6; ++b)
            bad[at + 13 + b] = static_cast<char>(0xff);
        const std::string e = errorOf(bad, "zlib.fbx");
        EXPECT_NE(e.find("zlib.fbx: error: byte " + std::to_string(at)), std::string::npos) << e;
        EXPECT_NE(e.find("zlib"), std::string::npos) << e;
    }
    // A record end pointing outside the file.
    {
        std::string bad = good;
        const std::uint32_t far = static_cast<std::uint32_t>(good.size() + 1000);
        std::memcpy(bad.data() + 27, &far, 4);
        EXPECT_NE(errorOf(bad, "end.fbx").find("end.fbx: error: byte 27:"), std::string::npos);
    }
    // A record end inside its own header (found by fuzz_fbx: the name was read past the buffer).
    {
        std::string bad = good;
        const std::uint32_t inside = 27 + 5;
        std::memcpy(bad.data() + 27, &inside, 4);
        EXPECT_NE(errorOf(bad, "hdr.fbx").find("hdr.fbx: error: byte "), std::string::npos);
    }
}

TEST(Fbx, BrokenAsciiVariantsAreRefusedWithTheLine)
{
    const std::string good = mixamoLike();
    ASSERT_TRUE(errorOf(good, "ok.fbx").empty());
    // Truncated in the middle of the Objects.
    const std::string cut = good.substr(0, good.find("AnimationCurve: 33"));
    EXPECT_NE(errorOf(cut, "cut.fbx").find("cut.fbx:"), std::string::npos);
    EXPECT_NE(errorOf(cut, "cut.fbx").find("expected '}'"), std::string::npos) << errorOf(cut, "cut.fbx");
    // An unclosed string: its line.
    std::string quote = good;
    quote.replace(quote.find("\"Model::mixamorig:Spine\""), 1, "");
    std::string e = errorOf(quote, "quote.fbx");
    EXPECT_FALSE(e.empty());
    // Keys: times and values disagree in number (line of the curve).
    const std::string fewer = mixamoLike("0");
    const int curveLine = 1
        + static_cast<int>(std::count(fewer.begin(), fewer.begin() + fewer.find("AnimationCurve: 33"), '\n'));
    e = errorOf(fewer, "keys.fbx");
    EXPECT_NE(e.find("keys.fbx:" + std::to_string(curveLine) + ": error: curve has 2 key times but 1 values"),
        std::string::npos) << e;
    // A value that is not a number where one is required.
    e = errorOf(mixamoLike("0,nonsense"), "word.fbx");
    EXPECT_NE(e.find("word.fbx:"), std::string::npos) << e;
    // Not an FBX file at all.
    EXPECT_NE(errorOf("hello world", "text.fbx").find("text.fbx:"), std::string::npos);
    EXPECT_NE(errorOf("", "empty.fbx").find("empty.fbx:"), std::string::npos);
}

} // namespace
} // namespace keypose
