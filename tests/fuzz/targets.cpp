#include "tests/fuzz/targets.h"

#include "core/evaluation/fmeasure.h"
#include "core/evaluation/truth.h"
#include "core/formats/fbx.h"
#include "core/keypose/edit_script.h"
#include "core/keypose/edits.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "core/kinematics/role_mapping_store.h"
#include "core/model/demo_clip.h"
#include "core/model/error.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <string>

namespace keypose::fuzz {
namespace {

std::string textOf(const std::uint8_t* data, std::size_t size)
{
    return std::string(reinterpret_cast<const char*>(data), size);
}

void require(bool ok, const std::string& what)
{
    if (!ok)
        throw FuzzInvariantError("fuzz invariant broken: " + what);
}

// The demo walk (31 CMU-named joints, 6 s at 120 fps), made once.
const Clip& demo()
{
    static const Clip clip = makeDemoClip(6.0);
    return clip;
}

// Reads the bytes front to back; past the end everything is 0.
struct Bytes {
    const std::uint8_t* data;
    std::size_t size;
    std::size_t pos = 0;

    std::uint8_t u8() { return pos < size ? data[pos++] : 0; }
    std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | u8() << 8); }
    float f32() // any bit pattern: NaN, ±inf, denormals, huge
    {
        std::uint32_t bits = u8() | u8() << 8 | u8() << 16 | static_cast<std::uint32_t>(u8()) << 24;
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return f;
    }
    std::size_t left() const { return size - std::min(pos, size); }
};

} // namespace

void truthInput(const std::uint8_t* data, std::size_t size)
{
    GroundTruth t;
    try {
        t = truthFromJsonText(textOf(data, size), "fuzz.truth.json");
    } catch (const ParseError&) {
        return;
    }
    require(std::is_sorted(t.frames.begin(), t.frames.end())
            && std::adjacent_find(t.frames.begin(), t.frames.end()) == t.frames.end(),
        "truth frames ascending and distinct");
    // What was read is written and read back equal (saveTruth then loadTruth).
    const GroundTruth back = truthFromJsonText(truthToJsonText(t), "fuzz.truth.json");
    require(back.clip == t.clip && back.category == t.category && back.frames == t.frames
            && back.madeBy == t.madeBy && back.method == t.method && back.tolerance == t.tolerance
            && back.span.has_value() == t.span.has_value()
            && (!t.span || (back.span->first == t.span->first && back.span->last == t.span->last)),
        "truth written and read back equal");
    try {
        const std::vector<int> detected { 0, 1, 5, 17, 100, 250, 1000 };
        scoreKeyposes(detected, t.frames, t.scoreOptions());
    } catch (const AnalysisError&) {
    }
}

void editsInput(const std::uint8_t* data, std::size_t size)
{
    KeyposeEdits e;
    try {
        e = editsFromJsonText(textOf(data, size), "fuzz.keypose.json");
    } catch (const ParseError&) {
        return;
    }
    for (const auto& [frame, on] : e.overrides)
        require(frame >= 0, "edited frames ≥ 0");
    require(editsFromJsonText(editsToJsonText("fuzz.bvh", e), "x") == e,
        "edits written and read back equal");
    const std::vector<int> automatic { 3, 10, 40 };
    const std::vector<int> after = applyEdits(automatic, e);
    require(std::is_sorted(after.begin(), after.end()), "edited keyposes in time order");
}

void roleMappingsInput(const std::uint8_t* data, std::size_t size)
{
    std::map<std::string, std::map<std::string, std::string>> mappings;
    try {
        mappings = roleMappingsFromJsonText(textOf(data, size), "role_mappings.json");
    } catch (const ParseError&) {
        return;
    }
    int tried = 0;
    for (const auto& [signature, mapping] : mappings) {
        if (++tried > 4) // findRoles costs ~0.1 ms; a few per input are enough
            break;
        try {
            const RoleMap roles = findRoles(demo().skeleton, mapping);
            for (int j : roles.featureJoints)
                require(j >= 0 && j < demo().skeleton.jointCount(), "feature joints exist");
        } catch (const AnalysisError&) {
        }
    }
}

void editScriptInput(const std::uint8_t* data, std::size_t size)
{
    std::vector<EditCommand> cmds;
    try {
        cmds = parseEditScript(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
    } catch (const ParseError& e) {
        require(e.line() >= 1 && e.column() >= 1, "edit script errors have a line and a column");
        return;
    }
    int line = 0;
    for (const EditCommand& c : cmds) {
        require(!c.clip.empty() && c.line > line, "a named clip on a later line");
        require(c.frame >= 0 && (c.op != EditCommand::Op::Reset || c.frame == 0), "frame ≥ 0");
        line = c.line;
    }
}

// Layout of the bytes: flags, frame count (u16 % 257), frame time (f32, any value: analyze()
// checks it), lead-in and lead-out, optional "NAME=VALUE;…" parameters up to a 0 byte, then the
// skeleton (flags bit 0–1 = 3: joints from the bytes; else the demo's) and the motion values
// (bits 2–3: the demo walk with cells overwritten, the walk scaled, or raw floats repeated).
void analyzeInput(const std::uint8_t* data, std::size_t size)
{
    constexpr int kMaxFrames = 256;  // ~25 runs/s under ASan at 512 frames, ~2 gait cycles at 256
    Bytes in { data, size };
    const std::uint8_t flags = in.u8();
    const int frames = in.u16() % (kMaxFrames + 1);
    const float frameTime = in.f32();
    Params params;
    params.leadIn = static_cast<int>(in.u8() % 8) - 1;
    params.leadOut = static_cast<int>(in.u8() % 8) - 1;
    params.heightNormalise = !(flags & 0x10);
    if (flags & 0x20) {
        std::string text;
        for (std::uint8_t c; (c = in.u8()) != 0 && text.size() < 256;)
            text += static_cast<char>(c);
        size_t start = 0;
        while (start <= text.size()) {
            size_t end = std::min(text.find(';', start), text.size());
            const std::string item = text.substr(start, end - start);
            const size_t eq = item.find('=');
            if (eq != std::string::npos) {
                try {
                    params.set(item.substr(0, eq), item.substr(eq + 1));
                } catch (const AnalysisError&) {
                    return;
                }
            }
            start = end + 1;
        }
        // Keep each run short: at most ~600 scales (the defaults make 72).
        if (params.rf > 0 && params.rf < 1 && params.fmin > 0 && params.fmax > params.fmin
            && std::log(params.fmin / params.fmax) / std::log(params.rf) > 600)
            return;
    }

    Clip clip;
    clip.path = "fuzz.bvh";
    const bool ownSkeleton = (flags & 3) == 3;
    if (ownSkeleton) {
        static const char* const kNames[] = { "Hips", "Spine", "Chest", "Neck", "Head",
            "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "RightShoulder", "RightArm",
            "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
            "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "root", "lhumerus", "x" };
        const int joints = 1 + in.u8() % 24;
        for (int j = 0; j < joints; ++j) {
            const int parent = j == 0 ? -1 : in.u8() % j;
            const std::uint8_t mask = in.u8();
            std::vector<Channel> channels;
            for (int c = 0; c < 6; ++c)
                if (mask & (1 << c))
                    channels.push_back(static_cast<Channel>(c));
            const Eigen::Vector3d offset(in.f32(), in.f32(), in.f32());
            std::string name = kNames[in.u8() % std::size(kNames)];
            if (clip.skeleton.find(name) >= 0)
                name += "_" + std::to_string(j);
            clip.skeleton.addJoint(name, parent, offset, channels, (mask & 0x40) != 0);
        }
    } else {
        clip.skeleton = demo().skeleton;
    }
    clip.motion.frameTime = frameTime;
    const int channels = clip.skeleton.channelCount();
    clip.motion.values.resize(frames, channels);
    const int mode = (flags >> 2) & 3;
    const ChannelMatrix& walk = demo().motion.values;
    if (!ownSkeleton && mode != 3) {
        for (int f = 0; f < frames; ++f)
            clip.motion.values.row(f) = walk.row(f % walk.rows());
        if (mode == 2) {
            const float scale = in.f32(), shift = in.f32();
            clip.motion.values = (clip.motion.values.array() * scale + shift).matrix();
        }
        // The rest: (frame u16, channel u8, value f32) cells overwritten.
        while (in.left() >= 7 && frames > 0 && channels > 0) {
            const int f = in.u16() % frames;
            const int c = in.u8() % channels;
            clip.motion.values(f, c) = in.f32();
        }
    } else {
        // Raw floats from the rest of the bytes, repeated to fill the matrix (zeros if none).
        const std::size_t start = in.pos, count = in.left() / 4;
        for (int f = 0; f < frames; ++f)
            for (int c = 0; c < channels; ++c) {
                const std::size_t k
                    = count ? (static_cast<std::size_t>(f) * channels + c) % count : 0;
                in.pos = start + 4 * k;
                clip.motion.values(f, c) = count ? in.f32() : 0.0f;
            }
    }

    Analysis a;
    try {
        a = analyze(clip, params);
    } catch (const AnalysisError&) {
        return;
    }
    // A clip too short to analyse returns with lastFrame = firstFrame - 1 (no used frames).
    require(a.frames == frames && a.firstFrame >= 0 && a.lastFrame < frames
            && a.lastFrame >= a.firstFrame - 1,
        "used frames inside the clip");
    require(std::is_sorted(a.keyposes.begin(), a.keyposes.end()), "keyposes in time order");
    for (int k : a.keyposes)
        require(k >= a.firstFrame && k <= a.lastFrame, "keyposes inside the used frames");
    for (const Candidate& c : a.candidates)
        require(c.frame >= 0 && c.frame < frames, "candidates inside the clip");
}

void fbxInput(const std::uint8_t* data, std::size_t size)
{
    // 250,000 values: a take's span amplifies (fuzz_fbx's second run: one key at 997 s made
    // 29,924 frames x 9 channels, 0.05 s in Release but over libFuzzer's 10 s under ASan on the
    // loaded machine; kept as a corpus file). Above the cap the reader refuses, which is tested.
    ParseLimits limits;
    limits.maxValues = 250'000;
    Clip clip;
    try {
        clip = parseFbx(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.fbx",
            {}, limits);
    } catch (const ParseError&) {
        return;
    }
    require(clip.motion.frameCount() >= 1, "an FBX clip has at least one frame");
    require(clip.motion.values.cols() == clip.skeleton.channelCount(),
        "one motion column per channel");
    require(clip.skeleton.jointCount() >= 1, "an FBX clip has a joint");
    for (Eigen::Index k = 0; k < clip.motion.values.size(); ++k)
        require(std::isfinite(clip.motion.values.data()[k]), "motion values are finite");
    require(clip.motion.frameTime > 0 && std::isfinite(clip.motion.frameTime), "frame time > 0");
    Pose pose;
    computePose(clip.skeleton, clip.motion.values.data(), pose);
    computePose(clip.skeleton, clip.motion.values.row(clip.motion.frameCount() - 1).data(), pose);
}

} // namespace keypose::fuzz
