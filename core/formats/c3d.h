// C3D reader (markers only): header, parameter section, Intel / DEC / MIPS processor formats,
// integer and float storage. Analog data is skipped. Debian ships no C3D library (apt-cache
// search c3d: none), so this is our own reader of the C3D.org specification.
#pragma once

#include "core/formats/limits.h"
#include "core/model/clip.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace keypose {

enum class C3dProcessor { Intel, Dec, Mips };
std::string_view c3dProcessorName(C3dProcessor p); // "Intel", "DEC", "MIPS"

// What a C3D file holds, positions in file units (POINT:UNITS), frames in file order.
struct C3dData {
    C3dProcessor processor = C3dProcessor::Intel;
    bool floatStorage = false; // POINT:SCALE < 0
    double scale = 1.0; // |POINT:SCALE|, applied to integer storage
    double rate = 0.0; // POINT:RATE (header rate when absent), frames per second
    std::string units; // POINT:UNITS, e.g. "mm", "m"
    int firstFrame = 1; // header's first frame number
    std::vector<std::string> labels; // one per point (POINT:LABELS, LABELS2, ...), trimmed
    // Labels listed in POINT:ANGLES / FORCES / MOMENTS / POWERS / SCALARS / REACTIONS: model
    // outputs stored as points (Vicon Plug-in Gait), not markers.
    std::vector<bool> modelOutput;
    int frames = 0;
    int points = 0;
    // frames x points x 3, row-major; a gap (negative residual) holds NaN.
    std::vector<float> xyz;
    std::string manufacturer; // MANUFACTURER:COMPANY / SOFTWARE when present
    Warnings warnings;

    bool isGap(int frame, int point) const
    {
        return xyz[(std::size_t(frame) * points + point) * 3]
            != xyz[(std::size_t(frame) * points + point) * 3];
    }
};

// Parses C3D bytes; `name` is used in messages. Throws ParseError
// ("x.c3d: error: byte 512: expected a parameter block ...") for anything malformed; never
// allocates more than the file's size can justify.
C3dData parseC3d(std::string_view bytes, const std::string& name, const ParseLimits& limits = {});

// Reads a .c3d file and turns its markers into a clip (core/formats/marker_clip.h).
Clip loadC3d(const std::string& path, const ParseLimits& limits = {});

} // namespace keypose
