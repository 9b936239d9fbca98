// The demo library: ~24 clips the project generates itself (no captured data), each with its
// exact ground truth, for a first run with no folder of one's own (issue 21) and as test data.
//
// Walks at three speeds and two styles, a run, jumps, a wave, punches and their mirror image,
// turns, sit-to-stand, an idle hold, a start–walk–stop, a Z-up and a ×100-scaled copy, a
// T-pose lead-in, an ASF/AMC pair, and four skeleton layouts (CMU-style, Mixamo-style names, the
// CMU ASF, a generic four-legged rig). The truth is what the generator knows: heel strikes
// (walks, runs), and in the key-framed clips every key at which the motion comes to rest
// (crouch, jump apex, landing, punch extension and guard, wave extremes, seated pose, …).
#pragma once

#include "core/evaluation/truth.h"
#include "core/model/clip.h"

#include <string>
#include <vector>

namespace keypose::demo {

// Bumped whenever a clip changes: a folder written by another version is rewritten.
constexpr int kGeneratorVersion = 1;

struct DemoClip {
    std::string file; // "walk.bvh", "cmu_walk.amc"
    std::string skeletonFile; // the .asf beside an .amc, else empty
    std::string layout; // the rig: "cmu", "mixamo", "cmu-asf", "four-legged"
    std::string description; // one line
    Clip clip; // as generated (ClipFormat::Generated; lengthUnitToMetres exact)
    GroundTruth truth;
};

// Every demo clip, in file-name order. Deterministic.
std::vector<DemoClip> makeDemoClips();

// Writes every clip (BVH, or ASF + AMC), its "<clip>.truth.json" and README.txt (whose first
// line names the generator version) into `dir`, creating it. Each file is written atomically;
// README.txt last, so a folder interrupted half-way is not taken for a current one.
// Returns the clip count. Throws std::runtime_error on I/O failure.
int writeDemoLibrary(const std::string& dir);

// True when `dir` holds a demo library of this generator version with every file present.
bool isCurrentDemoLibrary(const std::string& dir);
// True when `dir` holds a demo library of any version (its README.txt says so).
bool isDemoLibrary(const std::string& dir);

// Writes the library unless it is current. Returns true when it wrote.
bool ensureDemoLibrary(const std::string& dir);

} // namespace keypose::demo
