// libFuzzer harness: parseC3d + markerClip on arbitrary bytes must return a clip or throw
// ParseError, never crash, hang or exhaust memory. Also runs FK on the first and last frames.
#include "core/formats/c3d.h"
#include "core/formats/marker_clip.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/fuzz/fuzz_limits.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        const keypose::Clip clip =
            keypose::markerClip(keypose::parseC3d(bytes, "fuzz.c3d", keypose::fuzz::limits()),
                                "fuzz.c3d");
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
