// Writers for the two clip formats the readers take: BVH, and an ASF skeleton with its AMC motion.
// Used by the demo library (core/demo); the output reads back through loadClip to the same
// skeleton and, to the printed precision, the same channel values.
#pragma once

#include "core/model/clip.h"

#include <string>

namespace keypose {

// BVH text of `clip`: the hierarchy in joint order (which must be depth-first, as the readers
// produce), channels as in the skeleton, values with `decimals` decimals (offsets with one more).
std::string bvhText(const Clip& clip, int decimals = 4);

// ASF + AMC text of `clip`, whose skeleton has the shape loadAsf builds: joint 0 "root" with
// channels Xposition Yposition Zposition Zrotation Yrotation Xrotation, then one joint per bone at
// its start, each with rotations Z Y X or none, identity axes, every child of a bone at the same
// offset (the bone's tip) and a "<bone>_End" tip for leaf bones. `lengthScale` is the ASF's
// ":units length" (CMU: 0.45). Throws std::invalid_argument when the skeleton has another shape.
struct AsfAmcText {
    std::string asf, amc;
};
AsfAmcText asfAmcText(const Clip& clip, const std::string& name, double lengthScale = 0.45);

// Atomic: temp file in the same folder + rename. Throws std::runtime_error on I/O failure.
void writeFileAtomically(const std::string& path, const std::string& text);

} // namespace keypose
