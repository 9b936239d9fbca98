// C3D reader: every shared sample (../shared/formats/c3d) with the counts SOURCES.md states; the
// Eb015 set (one trial in four processor/storage encodings) gives the same positions; tiny files
// written here byte by byte (Intel / DEC / MIPS, integer / float, a gap, LABELS2, analog data,
// > 65535 frames) read exactly; broken variants are refused with the byte offset; a Plug-in Gait
// clip (NexGen_test1) is analysed with the 16 known points.
#include "core/formats/c3d.h"
#include "core/formats/clip_loader.h"
#include "core/formats/marker_clip.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/core/test_support.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>

namespace keypose {
namespace {

namespace fs = std::filesystem;

fs::path c3dDir()
{
    return test::mocapDir() / ".." / "formats" / "c3d";
}

#define REQUIRE_C3D(name, var)                                                                     \
    const fs::path var = c3dDir() / (name);                                                        \
    if (!fs::exists(var)) {                                                                        \
        if (test::inCi())                                                                          \
            FAIL() << "missing " << var << " (CI=true: the data folder is required)";              \
        GTEST_SKIP() << "missing " << var;                                                         \
    }

// ---- The shared samples, numbers from ../shared/formats/SOURCES.md -------------------------

struct Sample {
    const char* file;
    C3dProcessor processor;
    bool floatStorage;
    int points;
    int firstFrame;
    int frames; // as SOURCES.md states (header first..last)
    double rate;
    const char* units;
    const char* someLabel; // a label SOURCES.md names
};

const Sample kSamples[] = {
    { "c3dorg_sample00_Codamotion_gaitwands_19970212.c3d", C3dProcessor::Intel, true, 24, 1, 512,
        200, "mm", "L.ASIS" },
    { "c3dorg_sample00_MotionAnalysis_Walk1.c3d", C3dProcessor::Intel, true, 49, 1, 151, 60, "mm",
        "RKNE" },
    { "c3dorg_sample00_NexGen_test1.c3d", C3dProcessor::Intel, true, 40, 1, 721, 128, "m", "LFHD" },
    { "c3dorg_sample01_Eb015pi.c3d", C3dProcessor::Intel, false, 26, 1, 450, 50, "mm", "RFT1" },
    { "c3dorg_sample01_Eb015vr.c3d", C3dProcessor::Dec, true, 26, 1, 450, 50, "mm", "RFT1" },
    { "c3dorg_sample01_Eb015si.c3d", C3dProcessor::Mips, false, 26, 1, 450, 50, "mm", "RFT1" },
    { "c3dorg_sample01_Eb015sr.c3d", C3dProcessor::Mips, true, 26, 1, 450, 50, "mm", "RFT1" },
    { "c3dorg_sample03_gait-pig.c3d", C3dProcessor::Dec, false, 77, 1, 142, 50, "mm", "A22:LASI" },
    { "ezc3d_Qualisys.c3d", C3dProcessor::Intel, true, 55, 705, 340, 200, "mm", "L_IAS" },
    { "ezc3d_Optotrak.c3d", C3dProcessor::Intel, true, 54, 1, 1149, 30, "mm", "Marker_1" },
};

TEST(C3d, EverySharedSampleReadsWithItsStatedCounts)
{
    for (const Sample& s : kSamples) {
        SCOPED_TRACE(s.file);
        REQUIRE_C3D(s.file, path);
        const std::string bytes = test::readFile(path);
        const C3dData d = parseC3d(bytes, path.string());
        EXPECT_EQ(d.processor, s.processor);
        EXPECT_EQ(d.floatStorage, s.floatStorage);
        EXPECT_EQ(d.points, s.points);
        EXPECT_EQ(d.firstFrame, s.firstFrame);
        EXPECT_DOUBLE_EQ(d.rate, s.rate);
        EXPECT_EQ(d.units, s.units);
        EXPECT_NE(std::find(d.labels.begin(), d.labels.end(), s.someLabel), d.labels.end());
        // Optotrak's file (28,640 bytes) holds fewer frames than its header declares: the
        // whole frames that fit after the data start (block 8), 54 float markers = 864 bytes each.
        const int expectFrames = std::string(s.file) == "ezc3d_Optotrak.c3d"
            ? static_cast<int>((bytes.size() - 7 * 512) / (54 * 16))
            : s.frames;
        EXPECT_EQ(d.frames, expectFrames);
        const bool short_ = std::any_of(d.warnings.begin(), d.warnings.end(),
            [](const Warning& w) { return w.code == "frames-short"; });
        EXPECT_EQ(short_, expectFrames != s.frames);
        // Every position is finite or a gap; the clip loads through loadClip.
        for (float v : d.xyz)
            EXPECT_FALSE(std::isinf(v));
        const Clip clip = loadClip(path.string());
        EXPECT_EQ(clip.format, ClipFormat::C3d);
        EXPECT_EQ(clip.motion.frameCount(), expectFrames);
        EXPECT_DOUBLE_EQ(clip.motion.fps(), s.rate);
        EXPECT_EQ(clip.firstFrameNumber, s.firstFrame);
        EXPECT_DOUBLE_EQ(clip.lengthUnitToMetres, std::string(s.units) == "m" ? 1.0 : 0.001);
    }
}

TEST(C3d, Eb015EncodingsGiveTheSamePositions)
{
    const char* files[] = { "c3dorg_sample01_Eb015pi.c3d", "c3dorg_sample01_Eb015vr.c3d",
        "c3dorg_sample01_Eb015si.c3d", "c3dorg_sample01_Eb015sr.c3d" };
    std::vector<C3dData> all;
    for (const char* f : files) {
        REQUIRE_C3D(f, path);
        all.push_back(parseC3d(test::readFile(path), path.string()));
    }
    // SOURCES.md: frame 1, markers RFT1..RFT3, in mm (2 decimals).
    const double expected[3][3]
        = { { 248.58, 226.83, 37.42 }, { 212.67, 218.33, 88.92 }, { 243.58, 160.42, 38.08 } };
    for (std::size_t k = 0; k < all.size(); ++k) {
        SCOPED_TRACE(files[k]);
        for (int m = 0; m < 3; ++m)
            for (int a = 0; a < 3; ++a)
                EXPECT_NEAR(all[k].xyz[std::size_t(m) * 3 + std::size_t(a)], expected[m][a], 0.006);
    }
    // Every frame, every marker: equal within half a step of the integer storage (scale 0.0833)
    // and gaps in the same places.
    const double tol = 0.5 * all[0].scale + 1e-3;
    ASSERT_GT(all[0].scale, 0.08);
    for (std::size_t k = 1; k < all.size(); ++k) {
        SCOPED_TRACE(files[k]);
        ASSERT_EQ(all[k].xyz.size(), all[0].xyz.size());
        int bad = 0, gaps = 0;
        for (std::size_t i = 0; i < all[0].xyz.size(); ++i) {
            const float a = all[0].xyz[i], b = all[k].xyz[i];
            if (std::isnan(a) || std::isnan(b)) {
                gaps += std::isnan(a);
                bad += std::isnan(a) != std::isnan(b);
                continue;
            }
            bad += !(std::abs(a - b) <= tol);
        }
        EXPECT_EQ(bad, 0);
        EXPECT_GT(gaps, 0); // the trial has gaps: the comparison covered them
    }
}

// ---- Hand-made files --------------------------------------------------------------------------

// Writes a C3D file as the specification lays it out, in any processor format.
class C3dWriter {
public:
    C3dProcessor proc = C3dProcessor::Intel;
    bool floatStorage = false;
    double scale = 0.5;
    double rate = 100;
    int analogPerFrame = 0; // header word 3, values per frame skipped by the reader
    int firstFrame = 1;
    int lastFrame = 0; // 0: firstFrame + frames - 1
    std::vector<std::string> labels; // POINT:LABELS
    std::vector<std::string> labels2; // POINT:LABELS2
    std::string units = "mm";
    std::vector<std::pair<std::string, std::vector<int>>> extraInt16; // "GROUP:NAME" int arrays
    // frames x points x {x, y, z, residual}; residual < 0 = a gap
    std::vector<std::vector<std::array<double, 4>>> data;

    std::string bytes() const
    {
        const int points
            = static_cast<int>(data.empty() ? labels.size() + labels2.size() : data[0].size());
        const int frames = static_cast<int>(data.size());
        std::string params;
        auto u8 = [](std::string& s, int v) { s += static_cast<char>(v & 0xff); };
        auto i16 = [&](std::string& s, int v) {
            if (proc == C3dProcessor::Mips) {
                u8(s, v >> 8);
                u8(s, v);
            } else {
                u8(s, v);
                u8(s, v >> 8);
            }
        };
        auto f32 = [&](std::string& s, double value) { s += floatBytes(value); };
        // Groups 1 POINT, 2 TRIAL; parameters after.
        auto entry = [&](int id, const std::string& name, const std::string& body) {
            u8(params, static_cast<int>(name.size()));
            u8(params, id);
            params += name;
            i16(params, static_cast<int>(body.size()) + 2);
            params += body;
        };
        entry(-1, "POINT", std::string(1, '\0'));
        entry(-2, "TRIAL", std::string(1, '\0'));
        auto intParam = [&](int group, const std::string& name, const std::vector<int>& v) {
            std::string b;
            u8(b, 2);
            if (v.size() == 1) {
                u8(b, 0);
            } else {
                u8(b, 1);
                u8(b, static_cast<int>(v.size()));
            }
            for (int x : v)
                i16(b, x);
            u8(b, 0);
            entry(group, name, b);
        };
        auto floatParam = [&](int group, const std::string& name, double v) {
            std::string b;
            u8(b, 4);
            u8(b, 0);
            f32(b, v);
            u8(b, 0);
            entry(group, name, b);
        };
        auto charParam
            = [&](int group, const std::string& name, const std::vector<std::string>& v, int len) {
                  std::string b;
                  u8(b, -1);
                  u8(b, 2);
                  u8(b, len);
                  u8(b, static_cast<int>(v.size()));
                  for (const auto& s : v)
                      b += (s + std::string(std::size_t(len), ' ')).substr(0, std::size_t(len));
                  u8(b, 0);
                  entry(group, name, b);
              };
        intParam(1, "USED", { points });
        floatParam(1, "SCALE", floatStorage ? -scale : scale);
        floatParam(1, "RATE", rate);
        charParam(1, "LABELS", labels, 8);
        if (!labels2.empty())
            charParam(1, "LABELS2", labels2, 8);
        charParam(1, "UNITS", { units }, 4);
        for (const auto& [key, v] : extraInt16) {
            const auto colon = key.find(':');
            intParam(key.substr(0, colon) == "POINT" ? 1 : 2, key.substr(colon + 1), v);
        }
        params += std::string(2, '\0'); // end
        const int paramBlocks = static_cast<int>((params.size() + 4 + 511) / 512);
        const int dataBlock = 2 + paramBlocks + 1;

        std::string header;
        u8(header, 2);
        u8(header, 0x50);
        i16(header, points);
        i16(header, analogPerFrame);
        i16(header, firstFrame);
        i16(header, lastFrame ? lastFrame : firstFrame + frames - 1);
        i16(header, 0);
        f32(header, floatStorage ? -scale : scale);
        i16(header, dataBlock);
        i16(header, 0);
        f32(header, rate);
        header.resize(512, '\0');

        std::string out = header;
        std::string pblock;
        u8(pblock, 1);
        u8(pblock, 0x50);
        u8(pblock, paramBlocks);
        u8(pblock, proc == C3dProcessor::Intel ? 84 : proc == C3dProcessor::Dec ? 85 : 86);
        pblock += params;
        pblock.resize(std::size_t(dataBlock - 2) * 512, '\0');
        out += pblock;
        for (const auto& frame : data) {
            for (const auto& p : frame)
                for (int a = 0; a < 4; ++a) {
                    if (floatStorage)
                        f32(out, a < 3 ? p[std::size_t(a)] : p[3]);
                    else
                        i16(out,
                            static_cast<int>(
                                std::lround(a < 3 ? p[std::size_t(a)] / scale : p[3])));
                }
            for (int k = 0; k < analogPerFrame; ++k) {
                if (floatStorage)
                    f32(out, 12345.0);
                else
                    i16(out, 12345);
            }
        }
        return out;
    }

    std::string floatBytes(double value) const
    {
        float f = static_cast<float>(value);
        if (proc == C3dProcessor::Dec)
            f *= 4.0f; // VAX F: bias 128, hidden bit at 0.1b
        std::uint32_t bits;
        std::memcpy(&bits, &f, 4);
        std::string s(4, '\0');
        auto put = [&](int i, std::uint32_t v) { s[std::size_t(i)] = static_cast<char>(v & 0xff); };
        if (value == 0 && proc == C3dProcessor::Dec)
            bits = 0;
        switch (proc) {
        case C3dProcessor::Intel:
            for (int i = 0; i < 4; ++i)
                put(i, bits >> (8 * i));
            break;
        case C3dProcessor::Mips:
            for (int i = 0; i < 4; ++i)
                put(i, bits >> (8 * (3 - i)));
            break;
        case C3dProcessor::Dec: // high 16-bit word first, each word little-endian
            put(0, bits >> 16);
            put(1, bits >> 24);
            put(2, bits);
            put(3, bits >> 8);
            break;
        }
        return s;
    }
};

// Three markers over five frames; B is a gap at frames 1 and 2. Values are multiples of 0.5 so
// that integer storage with scale 0.5 holds them exactly.
C3dWriter tinyFile(C3dProcessor proc, bool floatStorage)
{
    C3dWriter w;
    w.proc = proc;
    w.floatStorage = floatStorage;
    w.labels = { "A", "B" };
    w.labels2 = { "C" };
    w.analogPerFrame = 3;
    for (int f = 0; f < 5; ++f) {
        std::vector<std::array<double, 4>> frame = {
            { 10.0 + f, -20.5, 300.0, 1.0 },
            { f == 1 || f == 2 ? 0.0 : 2.0 * f, 5.0, -1.5 * f, f == 1 || f == 2 ? -1.0 : 2.0 },
            { 0.5, 1000.0 - f, 7.0, 0.0 },
        };
        w.data.push_back(frame);
    }
    return w;
}

TEST(C3d, TinyFileReadsExactlyInEveryEncoding)
{
    for (C3dProcessor proc : { C3dProcessor::Intel, C3dProcessor::Dec, C3dProcessor::Mips })
        for (bool fl : { false, true }) {
            SCOPED_TRACE(std::string(c3dProcessorName(proc)) + (fl ? " float" : " int"));
            const C3dWriter w = tinyFile(proc, fl);
            const C3dData d = parseC3d(w.bytes(), "tiny.c3d");
            EXPECT_EQ(d.processor, proc);
            EXPECT_EQ(d.floatStorage, fl);
            ASSERT_EQ(d.points, 3);
            ASSERT_EQ(d.frames, 5);
            EXPECT_EQ(d.labels, (std::vector<std::string> { "A", "B", "C" }));
            EXPECT_DOUBLE_EQ(d.rate, 100.0);
            EXPECT_EQ(d.units, "mm");
            for (int f = 0; f < 5; ++f)
                for (int m = 0; m < 3; ++m) {
                    const auto& p = w.data[std::size_t(f)][std::size_t(m)];
                    if (p[3] < 0) {
                        EXPECT_TRUE(d.isGap(f, m)) << f << " " << m;
                        continue;
                    }
                    for (int a = 0; a < 3; ++a)
                        EXPECT_EQ(d.xyz[(std::size_t(f) * 3 + std::size_t(m)) * 3 + std::size_t(a)],
                            static_cast<float>(p[std::size_t(a)]))
                            << f << " " << m << " " << a;
                }
        }
}

TEST(C3d, TinyClipHasMarkersAsJointsAndRecordsGaps)
{
    const C3dWriter w = tinyFile(C3dProcessor::Intel, false);
    const Clip clip = markerClip(parseC3d(w.bytes(), "tiny.c3d"), "tiny.c3d");
    // Root "centroid" + A, B, C, each with X/Y/Z position channels.
    ASSERT_EQ(clip.skeleton.jointCount(), 4);
    EXPECT_EQ(clip.skeleton.names[1], "A");
    EXPECT_EQ(clip.skeleton.names[3], "C");
    EXPECT_TRUE(clip.markerSet.empty());
    EXPECT_TRUE(clip.roleHints.empty());
    // B's gap: frames 1..2, recorded and warned about.
    ASSERT_EQ(clip.gaps.size(), 1u);
    EXPECT_EQ(clip.gaps[0].joint, 2);
    EXPECT_EQ(clip.gaps[0].first, 1);
    EXPECT_EQ(clip.gaps[0].last, 2);
    EXPECT_TRUE(std::any_of(clip.warnings.begin(), clip.warnings.end(),
        [](const Warning& x) { return x.code == "c3d-gaps"; }));
    // World positions by FK: the file's values where seen; in the gap B is linear between
    // frame 0 (0, 5, 0) and frame 3 (6, 5, -4.5): frame 1 = (2, 5, -1.5), frame 2 = (4, 5, -3).
    Pose pose;
    const double gapB[2][3] = { { 2, 5, -1.5 }, { 4, 5, -3 } };
    for (int f = 0; f < 5; ++f) {
        computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
        for (int m = 0; m < 3; ++m)
            for (int a = 0; a < 3; ++a) {
                const double want = m == 1 && (f == 1 || f == 2)
                    ? gapB[f - 1][a]
                    : w.data[std::size_t(f)][std::size_t(m)][std::size_t(a)];
                EXPECT_NEAR(pose.positions[std::size_t(m + 1)][a], want, 1e-3) << f << m << a;
            }
        // The root is the markers' centroid.
        const Eigen::Vector3d c = (pose.positions[1] + pose.positions[2] + pose.positions[3]) / 3.0;
        EXPECT_NEAR((pose.positions[0] - c).norm(), 0.0, 1e-3);
    }
}

TEST(C3d, GapFillIsLinearOverShortGapsAndHoldsOverLongOnes)
{
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // Hand-worked: a 2-frame gap between 1 and 4 is linear (2, 3); a 4-frame gap (> 3 allowed)
    // holds 4; the leading gap holds the first seen value 1... written after filling.
    std::vector<float> s = { nan, 1, nan, nan, 4, nan, nan, nan, nan, 9, nan };
    const auto runs = fillGaps(s, 3);
    EXPECT_EQ(
        runs, (std::vector<std::pair<int, int>> { { 0, 0 }, { 2, 3 }, { 5, 8 }, { 10, 10 } }));
    EXPECT_EQ(s, (std::vector<float> { 1, 1, 2, 3, 4, 4, 4, 4, 4, 9, 9 }));
}

TEST(C3d, MoreThan65535FramesFromTrialFields)
{
    C3dWriter w;
    w.labels = { "A" };
    w.lastFrame = 65535; // the header's 16-bit words are full
    const int frames = 70000;
    w.data.assign(frames, { { 1.0, 2.0, 3.0, 0.0 } });
    w.data.back()[0] = { 4.0, 5.0, 6.0, 0.0 };
    // TRIAL:ACTUAL_START_FIELD = 1, ACTUAL_END_FIELD = 70000 as two 16-bit words (low first).
    w.extraInt16 = { { "TRIAL:ACTUAL_START_FIELD", { 1, 0 } },
        { "TRIAL:ACTUAL_END_FIELD", { frames & 0xffff, frames >> 16 } } };
    const C3dData d = parseC3d(w.bytes(), "long.c3d");
    ASSERT_EQ(d.frames, frames);
    EXPECT_EQ(d.xyz[std::size_t(frames - 1) * 3], 4.0f);
}

// ---- Broken files ------------------------------------------------------------------------------

std::string errorOf(const std::string& bytes)
{
    try {
        parseC3d(bytes, "bad.c3d");
    } catch (const ParseError& e) {
        return e.what();
    }
    return "";
}

TEST(C3d, BrokenFilesAreRefusedWithTheByteOffset)
{
    const std::string good = tinyFile(C3dProcessor::Intel, false).bytes();
    // Truncated inside the header.
    EXPECT_NE(
        errorOf(good.substr(0, 100)).find("bad.c3d: error: byte 0: expected a 512-byte C3D header"),
        std::string::npos)
        << errorOf(good.substr(0, 100));
    // Not C3D at all.
    std::string notC3d = good;
    notC3d[1] = 'x';
    EXPECT_NE(errorOf(notC3d).find("byte 1: expected the C3D key 0x50"), std::string::npos);
    // Parameter block pointer beyond the file, and pointing at the data.
    std::string far = good;
    far[0] = static_cast<char>(200);
    EXPECT_NE(errorOf(far).find("byte 101888: expected a parameter block at block 200"),
        std::string::npos)
        << errorOf(far);
    std::string atData = good;
    atData[0] = 4; // block 4 = the data (header 1, parameters 2..3)
    EXPECT_NE(
        errorOf(atData).find("expected a parameter block with processor type"), std::string::npos)
        << errorOf(atData);
    // Truncated before the first whole frame: the data starts at byte 1536.
    EXPECT_NE(
        errorOf(good.substr(0, 1536 + 10)).find("byte 1536: expected 5 frames"), std::string::npos)
        << errorOf(good.substr(0, 1546));
    // Absurd counts: 65535 points x 65535 frames is refused from the file's size, no allocation.
    std::string absurd = good;
    absurd[2] = absurd[3] = static_cast<char>(0xff);
    absurd[8] = absurd[9] = static_cast<char>(0xff);
    EXPECT_NE(errorOf(absurd).find("expected 65535 frames"), std::string::npos) << errorOf(absurd);
    // A parameter whose dimensions claim more bytes than the file holds.
    std::string dims = good;
    const auto labels = dims.find("LABELS");
    ASSERT_NE(labels, std::string::npos);
    dims[labels + 6 + 2 + 2] = static_cast<char>(200); // length 8 -> 200
    dims[labels + 6 + 2 + 3] = static_cast<char>(200); // count 2 -> 200
    EXPECT_NE(errorOf(dims).find("expected the values of parameter LABELS"), std::string::npos)
        << errorOf(dims);
    // A rate of 0 (POINT:RATE and the header).
    C3dWriter w = tinyFile(C3dProcessor::Intel, true);
    w.rate = 0;
    EXPECT_NE(errorOf(w.bytes()).find("expected a frame rate"), std::string::npos);
}

TEST(C3d, RealFileCutInsideTheDataKeepsTheWholeFrames)
{
    REQUIRE_C3D("c3dorg_sample01_Eb015pi.c3d", path);
    const std::string bytes = test::readFile(path).substr(0, 100000);
    const C3dData d = parseC3d(bytes, "cut.c3d");
    // Data from block 11 (byte 5120); a frame is 26 markers x 4 words + 16 analog channels x 4
    // samples, 2 bytes each = 336 bytes (SOURCES.md: 16 analog at 200 Hz = 4 per 50 Hz frame).
    EXPECT_EQ(d.frames, (100000 - 5120) / 336);
    EXPECT_TRUE(std::any_of(d.warnings.begin(), d.warnings.end(),
        [](const Warning& x) { return x.code == "frames-short"; }));
    // Every cut of the header and parameter section is an error or a clip, never a crash.
    const std::string whole = test::readFile(path);
    for (std::size_t n = 0; n < 5120; n += 97) {
        try {
            parseC3d(whole.substr(0, n), "cut.c3d");
        } catch (const ParseError&) {
        }
    }
}

// ---- Markers analysed --------------------------------------------------------------------------

TEST(C3d, UnknownLabelsAreAnalysedGenericRelativeToTheCentroid)
{
    REQUIRE_C3D("c3dorg_sample01_Eb015pi.c3d", path);
    const Clip clip = loadClip(path.string());
    EXPECT_TRUE(clip.markerSet.empty());
    const Analysis a = analyze(clip, Params {});
    EXPECT_TRUE(a.roles.generic);
    EXPECT_EQ(a.roles.pelvis, 0); // the centroid joint
    EXPECT_EQ(a.roles.featureJoints.size(), std::size_t(clip.skeleton.jointCount() - 1));
    EXPECT_FALSE(a.keyposes.empty());
    // Marker 1 (RFT1) at frame 0 by FK is the file's position (SOURCES.md).
    Pose pose;
    computePose(clip.skeleton, clip.motion.values.row(0).data(), pose);
    EXPECT_EQ(clip.skeleton.names[1], "RFT1");
    EXPECT_NEAR(pose.positions[1].x(), 248.58, 0.01);
    EXPECT_NEAR(pose.positions[1].y(), 226.83, 0.01);
    EXPECT_NEAR(pose.positions[1].z(), 37.42, 0.01);
}

TEST(C3d, PlugInGaitClipUsesTheSixteenKnownPoints)
{
    REQUIRE_C3D("c3dorg_sample00_NexGen_test1.c3d", path);
    const std::string bytes = test::readFile(path);
    const C3dData raw = parseC3d(bytes, path.string());
    const Clip clip = loadClip(path.string());
    EXPECT_EQ(clip.markerSet, "plug-in-gait");
    const Analysis a = analyze(clip, Params {});
    ASSERT_FALSE(a.roles.generic);
    EXPECT_EQ(a.roles.scheme, "plug-in-gait markers");
    ASSERT_EQ(a.roleJoints.size(), 16u);
    EXPECT_EQ(a.roleJoints[static_cast<int>(Role::LShoulder)], "LSHO");
    EXPECT_EQ(a.roleJoints[static_cast<int>(Role::RKnee)], "RKNE");
    EXPECT_EQ(a.roleJoints[static_cast<int>(Role::LToe)], "LTOE");
    EXPECT_EQ(clip.skeleton.names[std::size_t(a.roles.pelvis)], "Pelvis");
    EXPECT_FALSE(a.keyposes.empty());

    // Independent of the clip: from the raw markers of a frame, the wrist is the mid of LWRA and
    // LWRB, the head the mean of the four head markers, the pelvis frame X along LASI -> RASI.
    auto raw3 = [&](int f, const char* label) {
        const auto it = std::find(raw.labels.begin(), raw.labels.end(), label);
        EXPECT_NE(it, raw.labels.end()) << label;
        const std::size_t i = std::size_t(it - raw.labels.begin());
        const float* p = &raw.xyz[(std::size_t(f) * std::size_t(raw.points) + i) * 3];
        return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    const int f = 300;
    for (const char* l : { "LWRA", "LWRB", "LFHD", "RFHD", "LBHD", "RBHD", "LASI", "RASI" })
        ASSERT_FALSE(std::isnan(raw3(f, l).x())) << l << " is a gap at frame " << f;
    Pose pose;
    computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
    const auto& rj = a.roles.joints;
    EXPECT_NEAR((pose.positions[std::size_t(rj[int(Role::LWrist)])]
                    - 0.5 * (raw3(f, "LWRA") + raw3(f, "LWRB")))
                    .norm(),
        0.0, 1e-5);
    EXPECT_NEAR(
        (pose.positions[std::size_t(rj[int(Role::Head)])]
            - 0.25 * (raw3(f, "LFHD") + raw3(f, "RFHD") + raw3(f, "LBHD") + raw3(f, "RBHD")))
            .norm(),
        0.0, 1e-5);
    const Eigen::Vector3d x = (raw3(f, "RASI") - raw3(f, "LASI")).normalized();
    EXPECT_NEAR((pose.rotations[std::size_t(a.roles.pelvis)].col(0) - x).norm(), 0.0, 1e-4);
    EXPECT_NEAR(pose.rotations[std::size_t(a.roles.pelvis)].determinant(), 1.0, 1e-6);
}

} // namespace
} // namespace keypose
