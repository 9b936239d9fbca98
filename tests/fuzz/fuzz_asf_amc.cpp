// libFuzzer harness for the ASF and AMC readers. The input is split at the first "\n@@\n": the
// part before is the .asf, the part after the .amc; without the marker the whole input is tried
// as an .asf and as an .amc against a fixed hand-made skeleton. ParseError is the only
// acceptable failure.
#include "core/formats/asf_amc.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/fuzz/fuzz_limits.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace {

constexpr std::string_view kSkeleton = R"(:version 1.10
:units
  length 0.45
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    name lfemur
    direction 0 -1 0
    length 7
    axis 0 0 20 XYZ
    dof rx ry rz
  end
  begin
    name ltibia
    direction 0 -1 0
    length 7
    axis 0 0 20 ZYX
    dof rx tx
  end
:hierarchy
  begin
    root lfemur
    lfemur ltibia
  end
)";

void tryAmc(std::string_view amc, const keypose::AsfSkeleton& asf)
{
    try {
        const keypose::Clip clip
            = keypose::parseAmc(amc, "fuzz.amc", asf, 120.0, keypose::fuzz::limits());
        if (clip.motion.frameCount() > 0) {
            keypose::Pose pose;
            keypose::computePose(clip.skeleton, clip.motion.values.data(), pose);
        }
    } catch (const keypose::ParseError&) {
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    static const keypose::AsfSkeleton fixed = keypose::parseAsf(kSkeleton, "fixed.asf");
    const auto marker = text.find("\n@@\n");
    if (marker == std::string_view::npos) {
        try {
            keypose::parseAsf(text, "fuzz.asf", keypose::fuzz::limits());
        } catch (const keypose::ParseError&) {
        }
        tryAmc(text, fixed);
        return 0;
    }
    try {
        const keypose::AsfSkeleton asf
            = keypose::parseAsf(text.substr(0, marker), "fuzz.asf", keypose::fuzz::limits());
        tryAmc(text.substr(marker + 4), asf);
    } catch (const keypose::ParseError&) {
    }
    return 0;
}
