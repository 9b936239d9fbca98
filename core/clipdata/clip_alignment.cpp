#include "core/clipdata/clip_alignment.h"

#include "core/keypose/edits.h"

namespace keypose {

AlignmentInput openForAlignment(const ClipHome& home, const ClipRef& ref, const Params& params)
{
    PipelineOptions options;
    options.upright = true;
    AlignmentInput out;
    out.opened = openClip(home, ref, params, options);
    const std::vector<int> keyposes = applyEdits(out.opened.analysis->keyposes, home.edits(ref));
    out.aligned = alignedClip(*out.opened.clip, out.opened.analysis->roles, keyposes);
    return out;
}

} // namespace keypose
