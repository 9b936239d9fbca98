// glTF 2.0 reader: every animated sample in ../shared/formats/gltf opens with the joint,
// animation and key counts of its SOURCES.md; .gltf and .glb of one model give the same clip;
// a tiny glTF built here (LINEAR, STEP and CUBICSPLINE samplers, a rest rotation, a node above
// the skin) gives the joint positions of a hand computation; broken variants are refused.
#include "core/formats/clip_loader.h"
#include "core/formats/gltf.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/core/test_support.h"

#include <Eigen/Geometry>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <unistd.h>

namespace keypose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ../shared/formats/gltf: beside the mocap folder.
fs::path formatsDir()
{
    return (test::mocapDir() / ".." / "formats" / "gltf").lexically_normal();
}

#define REQUIRE_GLTF(relative, var)                                                                \
    const fs::path var = formatsDir() / (relative);                                                \
    if (!fs::exists(var)) {                                                                        \
        if (test::inCi())                                                                          \
            FAIL() << "missing " << var << " (CI=true: the data folder is required)";              \
        GTEST_SKIP() << "missing " << var;                                                         \
    }

struct Expected {
    const char* file;
    int joints;
    int animations;
    const char* animation; // "" = the first
    int keys; // keys of the densest sampler (SOURCES.md)
    double start, end; // key times, s
};

// From ../shared/formats/SOURCES.md (its "contents" column), not from this reader.
const Expected kExpected[] = {
    { "CesiumMan.glb", 19, 1, "", 49, 0.0, 2.0 },
    { "CesiumMan/CesiumMan.gltf", 19, 1, "", 49, 0.0, 2.0 },
    { "RiggedFigure.glb", 19, 1, "", 2, 0.0, 1.25 },
    { "RiggedFigure/RiggedFigure.gltf", 19, 1, "", 2, 0.0, 1.25 },
    { "RiggedSimple.glb", 2, 1, "", 3, 0.042, 2.083 },
    { "Fox.glb", 24, 3, "Survey", 83, 0.0, 3.417 },
    { "Fox.glb", 24, 3, "Walk", 18, 0.0, 0.708 },
    { "Fox.glb", 24, 3, "Run", 25, 0.0, 1.158 },
};

TEST(Gltf, EverySharedSampleOpensWithTheCountsOfSourcesMd)
{
    for (const Expected& e : kExpected) {
        SCOPED_TRACE(std::string(e.file) + "#" + e.animation);
        REQUIRE_GLTF(e.file, path);
        EXPECT_EQ(gltfAnimationNames(path.string()).size(), static_cast<std::size_t>(e.animations));
        const std::string ref = *e.animation ? path.string() + "#" + e.animation : path.string();
        const Clip clip = loadClip(ref);
        EXPECT_EQ(clip.format, ClipFormat::Gltf);
        EXPECT_EQ(clip.skeleton.jointCount(), e.joints);
        const double span = (clip.motion.frameCount() - 1) * clip.motion.frameTime;
        // Duration to the last key within half a frame (SOURCES.md rounds to 1 ms).
        EXPECT_NEAR(span, e.end - e.start, 0.5 * clip.motion.frameTime + 1e-3);
        const double keyRate = (e.keys - 1) / (e.end - e.start);
        if (keyRate >= 10.0 && std::abs(keyRate - 24.0) < 0.1) {
            // Dense, evenly spaced 24 fps keys: one frame per key.
            EXPECT_EQ(clip.motion.frameCount(), e.keys);
            EXPECT_NEAR(clip.motion.fps(), 24.0, 0.01);
        } else {
            // Sparse or uneven keys: 60 fps (docs/formats.md).
            EXPECT_NEAR(clip.motion.fps(), 60.0, 1e-9);
        }
        for (float v : clip.motion.values.reshaped())
            ASSERT_TRUE(std::isfinite(v));
        EXPECT_EQ(clip.lengthUnitToMetres, 1.0);
    }
}

TEST(Gltf, GltfAndGlbOfOneModelGiveTheSameClip)
{
    for (const auto& [a, b] : { std::pair { "CesiumMan.glb", "CesiumMan/CesiumMan.gltf" },
             std::pair { "RiggedFigure.glb", "RiggedFigure/RiggedFigure.gltf" } }) {
        SCOPED_TRACE(a);
        REQUIRE_GLTF(a, glb);
        REQUIRE_GLTF(b, gltf);
        const Clip x = loadClip(glb.string()), y = loadClip(gltf.string());
        EXPECT_EQ(x.skeleton.names, y.skeleton.names);
        EXPECT_EQ(x.skeleton.parents, y.skeleton.parents);
        ASSERT_EQ(x.skeleton.offsets.size(), y.skeleton.offsets.size());
        // The two JSON texts print some node numbers differently in the 17th digit
        // (2.7939699442924852e-09 vs 2.793969944292485e-09); the buffers are the same bytes.
        for (std::size_t j = 0; j < x.skeleton.offsets.size(); ++j)
            EXPECT_LT((x.skeleton.offsets[j] - y.skeleton.offsets[j]).norm(), 1e-12);
        EXPECT_EQ(x.motion.frameTime, y.motion.frameTime);
        ASSERT_EQ(x.motion.values.rows(), y.motion.values.rows());
        ASSERT_EQ(x.motion.values.cols(), y.motion.values.cols());
        EXPECT_LT((x.motion.values - y.motion.values).cwiseAbs().maxCoeff(), 1e-4f);
        for (int f = 0; f < x.motion.frameCount(); ++f) {
            const Pose px = poseAt(x, f), py = poseAt(y, f);
            for (int j = 0; j < x.skeleton.jointCount(); ++j)
                ASSERT_LT((px.positions[j] - py.positions[j]).norm(), 1e-6) << f << " " << j;
        }
    }
}

TEST(Gltf, FoxAnimationsAreAddressedByNameAndIndex)
{
    REQUIRE_GLTF("Fox.glb", path);
    EXPECT_EQ(
        gltfAnimationNames(path.string()), (std::vector<std::string> { "Survey", "Walk", "Run" }));
    const Clip first = loadClip(path.string());
    const Clip byIndex = loadClip(path.string() + "#1");
    const Clip byName = loadClip(path.string() + "#Walk");
    EXPECT_EQ(first.motion.frameCount(), 83); // Survey, the first
    EXPECT_EQ(byIndex.motion.frameCount(), 18);
    EXPECT_EQ((byIndex.motion.values - byName.motion.values).cwiseAbs().maxCoeff(), 0.0f);
    try {
        loadClip(path.string() + "#Jump");
        FAIL() << "no animation 'Jump'";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("Jump"), std::string::npos) << e.what();
    }
}

// ---- a tiny glTF built here ---------------------------------------------------------------

std::string base64(const std::string& bytes)
{
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8
            | (unsigned char)bytes[i + 2];
        for (int k = 3; k >= 0; --k)
            out += t[(v >> (6 * k)) & 63];
    }
    if (i < bytes.size()) {
        unsigned v = (unsigned char)bytes[i] << 16;
        if (i + 1 < bytes.size())
            v |= (unsigned char)bytes[i + 1] << 8;
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? t[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// Nodes: 0 "Armature" (outside the skin: translation (0,0,5), 90° about Z), 1 "hips" (skin
// root, rest rotation 90° about Y, translation LINEAR (0,1,0)->(1,1,0) over 0..0.5 s),
// 2 "spine" (offset (0,1,0), rotation STEP: identity, then 90° about Z from 0.25 s),
// 3 "arm" (offset (1,0,0), rotation CUBICSPLINE 0 -> 90° about X over 0..0.5 s, zero tangents),
// 4 "hand" (offset (0,0,1), no animation).
struct Tiny {
    json doc;
    std::string bin;
};

Tiny makeTiny()
{
    Tiny t;
    json views = json::array(), accessors = json::array();
    auto add = [&](const std::vector<float>& v, const char* type) {
        const std::size_t offset = t.bin.size();
        t.bin.append(reinterpret_cast<const char*>(v.data()), v.size() * 4);
        views.push_back(
            { { "buffer", 0 }, { "byteOffset", offset }, { "byteLength", v.size() * 4 } });
        const int comps = std::string(type) == "SCALAR" ? 1 : std::string(type) == "VEC3" ? 3 : 4;
        json a = { { "bufferView", views.size() - 1 }, { "componentType", 5126 },
            { "count", v.size() / comps }, { "type", type } };
        accessors.push_back(a);
        return accessors.size() - 1;
    };
    const float s = std::sqrt(0.5f);
    const auto tIn = add({ 0.0f, 0.5f }, "SCALAR");
    const auto tOut = add({ 0, 1, 0, 1, 1, 0 }, "VEC3");
    const auto rIn = add({ 0.0f, 0.25f }, "SCALAR");
    const auto rOut = add({ 0, 0, 0, 1, 0, 0, s, s }, "VEC4");
    const auto cIn = add({ 0.0f, 0.5f }, "SCALAR");
    const auto cOut = add({ 0, 0, 0, 0, /**/ 0, 0, 0, 1, /**/ 0, 0, 0, 0, 0, 0, 0, 0, /**/ s, 0, 0,
                              s, /**/ 0, 0, 0, 0 },
        "VEC4");
    t.doc = {
        { "asset", { { "version", "2.0" } } },
        { "scene", 0 },
        { "scenes", { { { "nodes", { 0 } } } } },
        { "nodes",
            { { { "name", "Armature" }, { "translation", { 0, 0, 5 } },
                  { "rotation", { 0, 0, s, s } }, { "children", { 1 } } },
                { { "name", "hips" }, { "translation", { 0, 1, 0 } },
                    { "rotation", { 0, s, 0, s } }, { "children", { 2 } } },
                { { "name", "spine" }, { "translation", { 0, 1, 0 } }, { "children", { 3 } } },
                { { "name", "arm" }, { "translation", { 1, 0, 0 } }, { "children", { 4 } } },
                { { "name", "hand" }, { "translation", { 0, 0, 1 } } } } },
        { "skins", { { { "joints", { 1, 2, 3, 4 } } } } },
        { "animations",
            { { { "name", "move" },
                { "samplers",
                    { { { "input", tIn }, { "output", tOut }, { "interpolation", "LINEAR" } },
                        { { "input", rIn }, { "output", rOut }, { "interpolation", "STEP" } },
                        { { "input", cIn }, { "output", cOut },
                            { "interpolation", "CUBICSPLINE" } } } },
                { "channels",
                    { { { "sampler", 0 },
                          { "target", { { "node", 1 }, { "path", "translation" } } } },
                        { { "sampler", 1 },
                            { "target", { { "node", 2 }, { "path", "rotation" } } } },
                        { { "sampler", 2 },
                            { "target", { { "node", 3 }, { "path", "rotation" } } } } } } } } },
        { "accessors", accessors },
        { "bufferViews", views },
        { "buffers", { { { "byteLength", t.bin.size() }, { "uri", "tiny.bin" } } } },
    };
    return t;
}

std::string makeGlb(json doc, const std::string& bin)
{
    doc["buffers"][0].erase("uri");
    std::string text = doc.dump();
    while (text.size() % 4)
        text += ' ';
    std::string b = bin;
    while (b.size() % 4)
        b += '\0';
    std::string out;
    auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(0x46546C67);
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + b.size()));
    u32(static_cast<std::uint32_t>(text.size()));
    u32(0x4E4F534A);
    out += text;
    u32(static_cast<std::uint32_t>(b.size()));
    u32(0x004E4942);
    out += b;
    return out;
}

class TempDir {
public:
    TempDir()
    {
        std::string tmpl = (fs::temp_directory_path() / "keypose-gltf-XXXXXX").string();
        m_path = ::mkdtemp(tmpl.data());
    }
    ~TempDir() { fs::remove_all(m_path); }
    const fs::path& path() const { return m_path; }
    fs::path write(const std::string& name, const std::string& bytes) const
    {
        std::ofstream(m_path / name, std::ios::binary) << bytes;
        return m_path / name;
    }

private:
    fs::path m_path;
};

// Hand computation: p_child = p_parent + R_parent · offset, rotations from the samplers'
// definitions (glTF 2.0 Appendix C) written out here independently of the reader.
std::vector<Eigen::Vector3d> handPositions(double t)
{
    using Eigen::AngleAxisd;
    using Eigen::Vector3d;
    const double pi = 3.14159265358979323846;
    const Eigen::Matrix3d armature = AngleAxisd(pi / 2, Vector3d::UnitZ()).toRotationMatrix();
    const Vector3d hipsT(2 * std::min(t, 0.5), 1, 0); // LINEAR (0,1,0) -> (1,1,0) over 0.5 s
    const Eigen::Matrix3d r0 = armature * AngleAxisd(pi / 2, Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Matrix3d r1 = t >= 0.25 ? AngleAxisd(pi / 2, Vector3d::UnitZ()).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity(); // STEP
    // CUBICSPLINE with zero tangents: q = h00·q0 + h01·q1, normalised.
    const double u = std::min(t, 0.5) / 0.5;
    const double h00 = 2 * u * u * u - 3 * u * u + 1, h01 = -2 * u * u * u + 3 * u * u;
    const double s = std::sqrt(0.5);
    const Eigen::Quaterniond q(h00 * 1 + h01 * s, h01 * s, 0, 0);
    const Eigen::Matrix3d r2 = q.normalized().toRotationMatrix();
    std::vector<Vector3d> p(4);
    p[0] = Vector3d(0, 0, 5) + armature * hipsT;
    p[1] = p[0] + r0 * Vector3d(0, 1, 0);
    p[2] = p[1] + r0 * r1 * Vector3d(1, 0, 0);
    p[3] = p[2] + r0 * r1 * r2 * Vector3d(0, 0, 1);
    return p;
}

void expectHandPositions(const Clip& clip)
{
    ASSERT_EQ(clip.skeleton.names, (std::vector<std::string> { "hips", "spine", "arm", "hand" }));
    // Keys at 0, 0.25, 0.5 s: evenly spaced but 4 fps (< 10), so 60 fps, 31 frames.
    EXPECT_NEAR(clip.motion.frameTime, 1.0 / 60.0, 1e-12);
    ASSERT_EQ(clip.motion.frameCount(), 31);
    for (int frame : { 0, 7, 10, 14, 15, 20, 30 }) {
        SCOPED_TRACE("frame " + std::to_string(frame));
        const Pose pose = poseAt(clip, frame);
        const auto expected = handPositions(frame / 60.0);
        for (int j = 0; j < 4; ++j)
            EXPECT_LT((pose.positions[j] - expected[j]).norm(), 1e-5)
                << clip.skeleton.names[j] << " at " << pose.positions[j].transpose()
                << ", hand computation " << expected[j].transpose();
    }
}

TEST(Gltf, TinyGltfGivesHandComputedJointPositions)
{
    const Tiny tiny = makeTiny();
    const TempDir dir;
    dir.write("tiny.bin", tiny.bin);
    const fs::path gltf = dir.write("tiny.gltf", tiny.doc.dump(2));
    const Clip external = loadClip(gltf.string());
    expectHandPositions(external);

    json inlined = tiny.doc;
    inlined["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(tiny.bin);
    const Clip data = parseGltf(inlined.dump(), "inline.gltf", {});
    expectHandPositions(data);

    const fs::path glb = dir.write("tiny.glb", makeGlb(tiny.doc, tiny.bin));
    const Clip binary = loadClip(glb.string());
    expectHandPositions(binary);
    EXPECT_EQ((binary.motion.values - external.motion.values).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Gltf, RestPoseIsTheNodesRestTransforms)
{
    // All channels zero (restPose) must be the glTF rest pose: the nodes' own TRS, by hand.
    using Eigen::AngleAxisd;
    using Eigen::Vector3d;
    const double pi = 3.14159265358979323846;
    const Tiny tiny = makeTiny();
    json d = tiny.doc;
    d["buffers"][0]["uri"] = "data:;base64," + base64(tiny.bin);
    const Clip clip = parseGltf(d.dump(), "rest.gltf", {});
    const Eigen::Matrix3d armature = AngleAxisd(pi / 2, Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Matrix3d r0 = armature * AngleAxisd(pi / 2, Vector3d::UnitY()).toRotationMatrix();
    std::vector<Vector3d> p(4);
    p[0] = Vector3d(0, 0, 5) + armature * Vector3d(0, 1, 0);
    p[1] = p[0] + r0 * Vector3d(0, 1, 0);
    p[2] = p[1] + r0 * Vector3d(1, 0, 0);
    p[3] = p[2] + r0 * Vector3d(0, 0, 1);
    const Pose rest = restPose(clip.skeleton);
    for (int j = 0; j < 4; ++j)
        EXPECT_LT((rest.positions[j] - p[j]).norm(), 1e-9) << clip.skeleton.names[j];
}

TEST(Gltf, ScaleAndMorphWeightsAreIgnoredWithAWarning)
{
    Tiny tiny = makeTiny();
    tiny.doc["nodes"][2]["scale"] = { 2, 2, 2 };
    tiny.doc["animations"][0]["channels"].push_back(
        { { "sampler", 0 }, { "target", { { "node", 4 }, { "path", "weights" } } } });
    const Clip clip = parseGltf(
        [&] {
            json d = tiny.doc;
            d["buffers"][0]["uri"] = "data:;base64," + base64(tiny.bin);
            return d.dump();
        }(),
        "w.gltf", {});
    std::set<std::string> codes;
    for (const Warning& w : clip.warnings)
        codes.insert(w.code);
    EXPECT_TRUE(codes.count("gltf-scale"));
    EXPECT_TRUE(codes.count("gltf-morph"));
    expectHandPositions(clip); // positions as without the scale
}

// ---- broken variants --------------------------------------------------------------------

std::string refusal(const std::function<void()>& load)
{
    try {
        load();
    } catch (const ParseError& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(Gltf, BrokenVariantsAreRefusedWithAClearMessage)
{
    REQUIRE_GLTF("CesiumMan.glb", glbPath);
    REQUIRE_GLTF("CesiumMan/CesiumMan.gltf", gltfPath);
    const TempDir dir;
    const std::string glb = test::readFile(glbPath);

    const fs::path truncated = dir.write("truncated.glb", glb.substr(0, glb.size() / 2));
    std::string msg = refusal([&] { loadClip(truncated.string()); });
    EXPECT_NE(msg.find("truncated.glb: error: byte 8:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;

    std::string bad = glb;
    bad[0] = 'x';
    const fs::path magic = dir.write("magic.glb", bad);
    msg = refusal([&] { loadClip(magic.string()); });
    EXPECT_NE(msg.find("magic.glb: error: byte 0: expected the GLB magic 'glTF', found 'xlTF'"),
        std::string::npos)
        << msg;

    // The .gltf without its .bin beside it.
    const fs::path lone = dir.write("CesiumMan.gltf", test::readFile(gltfPath));
    msg = refusal([&] { loadClip(lone.string()); });
    EXPECT_NE(msg.find("CesiumMan.gltf: error: buffer 0: expected the file 'CesiumMan0.bin'"),
        std::string::npos)
        << msg;

    // A sampler whose input names an accessor that does not exist.
    Tiny tiny = makeTiny();
    tiny.doc["animations"][0]["samplers"][1]["input"] = 99;
    dir.write("tiny.bin", tiny.bin);
    const fs::path badIndex = dir.write("bad-index.gltf", tiny.doc.dump());
    msg = refusal([&] { loadClip(badIndex.string()); });
    EXPECT_NE(msg.find("bad-index.gltf: error: accessor 99: expected an index into \"accessors\""),
        std::string::npos)
        << msg;

    // An accessor reaching past its bufferView.
    tiny = makeTiny();
    tiny.doc["accessors"][1]["count"] = 50;
    const fs::path overrun = dir.write("overrun.gltf", tiny.doc.dump());
    msg = refusal([&] { loadClip(overrun.string()); });
    EXPECT_NE(msg.find("overrun.gltf: error: accessor 1: expected 50 elements"), std::string::npos)
        << msg;

    // Broken JSON: the byte of the error.
    const fs::path syntax = dir.write("syntax.gltf", "{\"asset\": {\"version\": \"2.0\"},, }");
    msg = refusal([&] { loadClip(syntax.string()); });
    EXPECT_NE(msg.find("syntax.gltf: error: byte 29: expected valid JSON"), std::string::npos)
        << msg;

    // A node listed as its own ancestor.
    tiny = makeTiny();
    tiny.doc["nodes"][4]["children"] = { 1 };
    const fs::path cycle = dir.write("cycle.gltf", tiny.doc.dump());
    msg = refusal([&] { loadClip(cycle.string()); });
    EXPECT_NE(msg.find("cycle.gltf: error: node 1: expected one parent"), std::string::npos) << msg;

    // Two nodes outside the skin that are each other's child: a cycle without a second parent.
    tiny = makeTiny();
    tiny.doc["nodes"].push_back({ { "name", "a" }, { "children", { 6 } } });
    tiny.doc["nodes"].push_back({ { "name", "b" }, { "children", { 5 } } });
    const fs::path loop = dir.write("loop.gltf", tiny.doc.dump());
    msg = refusal([&] { loadClip(loop.string()); });
    EXPECT_NE(msg.find("loop.gltf: error: node 5: expected at most 256 levels of parents"),
        std::string::npos)
        << msg;

    // An animation longer than the value limit allows (one key moved to t = 10,000 s: 600,001
    // frames x 15 channels at 60 fps) is refused, not allocated.
    tiny = makeTiny();
    {
        std::string bin = tiny.bin;
        const float late = 10000.0f;
        std::memcpy(bin.data() + 4, &late, 4);  // accessor 0 = translation times {0, 0.5}
        json d = tiny.doc;
        d["buffers"][0]["uri"] = "data:;base64," + base64(bin);
        ParseLimits limits;
        limits.maxValues = 1'000'000;
        msg = refusal([&] { parseGltf(d.dump(), "long.gltf", {}, {}, limits); });
        EXPECT_NE(msg.find("long.gltf: error: expected at most 1000000 values"), std::string::npos)
            << msg;
    }

    // A rotation that is no quaternion.
    tiny = makeTiny();
    tiny.doc["nodes"][3]["rotation"] = { 0, 0, 0, 0 };
    const fs::path zero = dir.write("zero.gltf", tiny.doc.dump());
    msg = refusal([&] { loadClip(zero.string()); });
    EXPECT_NE(msg.find("zero.gltf: error: node 3.rotation: expected a unit quaternion"),
        std::string::npos)
        << msg;
}

} // namespace
} // namespace keypose
