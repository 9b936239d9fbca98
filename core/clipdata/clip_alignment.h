// A clip opened for an alignment (issue 19): the one pipeline (clip_pipeline.h), the keyposes as
// the user sees them (the analysis with the home's edits applied) and their poses
// (core/keypose/alignment.h). Shared by `keypose-cli align` and `thumbnails --align`.
#pragma once

#include "core/clipdata/clip_pipeline.h"
#include "core/keypose/alignment.h"

namespace keypose {

struct AlignmentInput {
    OpenedClip opened; // with drawClip (upright)
    AlignedClip aligned;
};

// Throws ParseError (also for a skeleton with no human roles: alignedClip).
AlignmentInput openForAlignment(const ClipHome& home, const ClipRef& ref, const Params& params);

} // namespace keypose
