// libFuzzer harness: parseGltf on arbitrary bytes (a .glb when they start with "glTF", else
// .gltf JSON; external buffer URIs are refused) must return a clip or throw ParseError, never
// crash, hang or exhaust memory. Also runs FK on the first and last frames of what it parsed.
#include "core/formats/gltf.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/fuzz/fuzz_limits.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    try {
        // 2 M values, not fuzz::limits()' 20 M: a glTF amplifies (one key at t = 8,200 s is
        // 492,000 frames, 0.5 s in Release but over libFuzzer's 10 s timeout under ASan).
        keypose::ParseLimits limits = keypose::fuzz::limits();
        limits.maxValues = 2'000'000;
        const keypose::Clip clip
            = keypose::parseGltf(bytes, glb ? "fuzz.glb" : "fuzz.gltf", {}, {}, limits);
        if (clip.motion.frameCount() > 0) {
            keypose::Pose pose;
            keypose::computePose(clip.skeleton, clip.motion.values.data(), pose);
            keypose::computePose(
                clip.skeleton, clip.motion.values.row(clip.motion.frameCount() - 1).data(), pose);
        }
    } catch (const keypose::ParseError&) {
    }
    return 0;
}
