// One pipeline for every clip that is opened (issue 15): load (the home reads the file, at the
// frame rate its parameters ask for) → the remembered role mapping → analyse (or the home's
// cached analysis, when it is for this file and these parameters) → upright for drawing. Each
// step is a free function; openClip runs them in order. The analyser is injectable so that a
// test can count how often a clip is analysed.
#pragma once

#include "core/clipdata/clip_home.h"
#include "core/keypose/extractor.h"

#include <functional>
#include <memory>

namespace keypose {

using Analyser = std::function<Analysis(const Clip&, const Params&, const AnalyzeControl&)>;

struct PipelineOptions {
    Analyser analyse; // default keypose::analyze
    AnalyzeControl control; // cancel flag and progress, handed to the analyser
    bool useCache = true; // take the home's cached analysis when there is one
    bool upright = false; // make OpenedClip::drawClip
    bool strictMappings = false; // an unreadable mapping store fails the clip (the CLI)
};

struct OpenedClip {
    std::shared_ptr<const Clip> clip;
    Params params; // as analysed: the ones asked for, with the remembered role mapping
    std::shared_ptr<Analysis> analysis; // not shared yet: the caller may adjust it
    bool fromCache = false; // the home's stored analysis, not analysed now
    // The clip as it is drawn (upright, the clip itself when +Y is already up); null unless
    // PipelineOptions::upright.
    std::shared_ptr<const Clip> drawClip;
    double loadMs = 0.0; // reading the file
};

// Step 1 and 2: the clip's file, at `params.fps` when > 0 (ClipHome::load).
Clip loadStep(const ClipHome& home, const ClipRef& ref, const Params& params);
// Step 3: `params`, with the role mapping remembered for the clip's skeleton when they carry
// none (withRememberedMapping over the home's store).
Params mappingStep(
    const ClipHome& home, const Params& params, const Clip& clip, bool strict = false);
// Step 4: the home's cached analysis when asked for and it has as many frames as the clip
// (else another version of the file), otherwise `analyse(clip, analysed, control)`. Sets
// `fromCache`.
std::shared_ptr<Analysis> analyseStep(const ClipHome& home, const ClipRef& ref, const Clip& clip,
    const Params& asked, const Params& analysed, const PipelineOptions& options,
    bool* fromCache = nullptr);
// Step 5: the upright copy every view draws (the clip itself when +Y is up).
std::shared_ptr<const Clip> drawStep(std::shared_ptr<const Clip> clip, const UpAxis& up);

// Every step, with `params` (the home's own, home.params(ref), when not given).
OpenedClip openClip(const ClipHome& home, const ClipRef& ref, const Params& params,
    const PipelineOptions& options = {});
OpenedClip openClip(const ClipHome& home, const ClipRef& ref, const PipelineOptions& options = {});

} // namespace keypose
