// Clips out as BVH (issue 16; docs/formats.md, "Export"): any clip with a skeleton — BVH, ASF/AMC,
// glTF — written as BVH, trimmed to a frame range, or rebuilt from its keyposes alone (a blocking
// pass for Blender, Maya, MotionBuilder: slerp between keyposes, or each keypose held).
//
// The written skeleton keeps the source's joints, names, order, OFFSETs, End Sites, frame time,
// length unit and up axis. A joint keeps its channels when BVH can carry its rotation in them;
// otherwise (an ASF joint with an axis frame, or fewer than three rotation axes where the
// interpolated rotation needs three) its rotation channels become Zrotation Yrotation Xrotation,
// after its position channels, and hold the joint's whole local rotation.
#pragma once

#include "core/model/clip.h"

#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace keypose {

enum class ExportMotion {
    Clip, // the frames as they are
    Keyframes, // rebuilt from the keyposes: rotations by slerp, positions linearly
    Hold, // each keypose held until the next (a stepped pass)
};

// Frames first … last, 0-based motion rows (what `analyze` prints), both included.
struct FrameRange {
    int first = 0;
    int last = 0;
};

// "FIRST:LAST" (either may be left empty: the clip's first / last frame) for a clip of
// `frameCount` frames. Throws std::invalid_argument naming what was expected.
FrameRange parseFrameRange(std::string_view text, int frameCount);

struct ExportOptions {
    int first = 0; // first frame written (0-based motion row)
    int last = -1; // last frame written, included; −1: the clip's last
    ExportMotion motion = ExportMotion::Clip;
    std::vector<int> keyposes; // Keyframes / Hold: the keyposes (edits applied), motion rows
    int decimals = 6; // channel values' decimals (offsets one more)
    // Called every few hundred frames with (frames done, frames in all); false cancels
    // (ExportCancelled is thrown, nothing is written).
    std::function<bool(int done, int total)> progress;
};

struct ExportCancelled : std::runtime_error {
    ExportCancelled() : std::runtime_error("export cancelled") {}
};

// The clip as it is written: a BVH-shaped skeleton (no axis frames) and its motion over the range.
// `path` and `format` as the source's, `format` Bvh. Throws std::invalid_argument on a bad range,
// no keyposes for Keyframes / Hold, or a skeleton BVH cannot hold (no joints).
Clip exportedClip(const Clip& source, const ExportOptions& options);

// exportedClip as BVH text.
std::string exportBvhText(const Clip& source, const ExportOptions& options);

// Writes exportBvhText to `outPath` atomically (temp file beside it + rename). Refuses an output
// that is the clip's own file (or its .asf): std::invalid_argument. I/O: std::runtime_error naming
// the file; the target is left as it was.
void exportBvh(const Clip& source, const std::string& outPath, const ExportOptions& options);

} // namespace keypose
