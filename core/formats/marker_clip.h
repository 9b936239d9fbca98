// Markers as a clip the engine analyses (docs/formats.md, "C3D"): a root joint "centroid" that
// carries the markers' centroid per frame, one child joint per marker carrying its position
// relative to the centroid (X/Y/Z position channels; the rest offsets are the mean positions).
// Generic mode then takes every marker relative to the centroid, scaled by the rest spread.
// A recognised Plug-in Gait set adds the joints the 16 roles need (midpoints of marker pairs,
// a "Pelvis" joint whose frame is built from the four pelvis markers) and role hints.
#pragma once

#include "core/formats/c3d.h"
#include "core/formats/limits.h"
#include "core/model/clip.h"

#include <string>
#include <vector>

namespace keypose {

// Gaps up to this long are filled by linear interpolation; longer ones hold the nearest seen
// value (the last one before the gap, or the first after it at the clip's start).
inline constexpr double kLinearGapSeconds = 0.25;

// One role of the paper from a marker set: the mean of these markers (labels without prefix).
struct MarkerRole {
    std::string role; // "LShoulder", … (roleName)
    std::vector<std::string> markers; // averaged
};
// The Vicon Plug-in Gait table (docs/formats.md): 16 roles, plus the pelvis markers
// LASI RASI LPSI RPSI.
const std::vector<MarkerRole>& plugInGaitRoles();
const std::vector<std::string>& plugInGaitPelvis();

// A label without its subject prefix ("Subject:LSHO" -> "LSHO"), upper case.
std::string markerKey(const std::string& label);

// Fills gaps of one coordinate series in place (NaN = gap); returns the gap runs [first, last].
std::vector<std::pair<int, int>> fillGaps(std::vector<float>& series, int maxLinearFrames);

// The clip of a parsed C3D file. Throws ParseError when no marker was ever seen.
Clip markerClip(const C3dData& data, const std::string& name);

} // namespace keypose
