#include "core/clipdata/clip_pipeline.h"

#include "core/kinematics/upright.h"

#include <chrono>

namespace keypose {

Clip loadStep(const ClipHome& home, const ClipRef& ref, const Params& params)
{
    return home.load(ref, params);
}

Params mappingStep(const ClipHome& home, const Params& params, const Clip& clip, bool strict)
{
    const std::shared_ptr<RoleMappingStore> mappings = home.roleMappings();
    return withRememberedMapping(params, clip.skeleton, mappings.get(), strict);
}

std::shared_ptr<Analysis> analyseStep(const ClipHome& home, const ClipRef& ref, const Clip& clip,
    const Params& asked, const Params& analysed, const PipelineOptions& options, bool* fromCache)
{
    if (fromCache)
        *fromCache = false;
    if (options.useCache) {
        if (std::optional<Analysis> a = home.cachedAnalysis(ref, asked);
            a && a->frames == clip.motion.frameCount()) {
            if (fromCache)
                *fromCache = true;
            return std::make_shared<Analysis>(std::move(*a));
        }
    }
    const Analyser analyse = options.analyse ? options.analyse : Analyser(&keypose::analyze);
    return std::make_shared<Analysis>(analyse(clip, analysed, options.control));
}

std::shared_ptr<const Clip> drawStep(std::shared_ptr<const Clip> clip, const UpAxis& up)
{
    if (!clip || (up.axis == 1 && up.sign == 1))
        return clip;
    return std::make_shared<const Clip>(uprightClip(*clip, up));
}

OpenedClip openClip(
    const ClipHome& home, const ClipRef& ref, const Params& params, const PipelineOptions& options)
{
    using namespace std::chrono;
    OpenedClip out;
    const auto t0 = steady_clock::now();
    out.clip = std::make_shared<const Clip>(loadStep(home, ref, params));
    out.loadMs = duration<double, std::milli>(steady_clock::now() - t0).count();
    out.params = mappingStep(home, params, *out.clip, options.strictMappings);
    out.analysis = analyseStep(home, ref, *out.clip, params, out.params, options, &out.fromCache);
    if (options.upright)
        out.drawClip = drawStep(out.clip, out.analysis->roles.up);
    return out;
}

OpenedClip openClip(const ClipHome& home, const ClipRef& ref, const PipelineOptions& options)
{
    return openClip(home, ref, home.params(ref), options);
}

} // namespace keypose
