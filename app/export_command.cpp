#include "app/export_command.h"

#include "core/clipdata/clip_pipeline.h"
#include "core/clipdata/folder_home.h"
#include "core/io/clip_export.h"
#include "core/keypose/edits.h"
#include "core/keypose/extractor.h"
#include "core/model/error.h"

#include <cstdio>
#include <exception>

namespace keypose::cli {

int runExport(const ExportOptions& options)
{
    const std::string& path = options.clip;
    Clip clip;
    keypose::ExportOptions out;
    try {
        // The one pipeline's steps (core/clipdata/clip_pipeline) over the clip's folder home.
        FolderHomeOptions homeOptions;
        homeOptions.load = options.load;
        const FolderHome home(std::move(homeOptions));
        const ClipRef ref(path);
        clip = loadStep(home, ref, options.params);
        if (!options.range.empty()) {
            const FrameRange r = parseFrameRange(options.range, clip.motion.frameCount());
            out.first = r.first;
            out.last = r.last;
        }
        if (options.keyframes) {
            // What the user sees: the automatic keyposes with the sidecar's edits applied.
            const std::shared_ptr<Analysis> analysis = analyseStep(
                home, ref, clip, options.params, mappingStep(home, options.params, clip), {});
            out.keyposes = applyEdits(analysis->keyposes, home.edits(ref));
            out.motion = options.hold ? ExportMotion::Hold : ExportMotion::Keyframes;
        }
    } catch (const ParseError& e) {
        std::fprintf(stderr, "%s\n", e.what()); // "file:line:column: error: …"
        return 1;
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "%s: error: --range: %s\n", path.c_str(), e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: error: %s\n", path.c_str(), e.what());
        return 1;
    }
    try {
        exportBvh(clip, options.bvhPath, out);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "%s: error: %s\n", path.c_str(), e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: error: %s\n", path.c_str(), e.what());
        return 1;
    }
    const int last = out.last < 0 ? clip.motion.frameCount() - 1 : out.last;
    std::printf("%s: wrote frames %d to %d (%d frames)", options.bvhPath.c_str(), out.first, last,
        last - out.first + 1);
    if (options.keyframes)
        std::printf(", %s from %zu keyposes", options.hold ? "held" : "slerped",
            out.keyposes.size());
    std::printf("\n");
    return 0;
}

} // namespace keypose::cli
