// `keypose-cli thumbnails`: render a clip's keyposes (with the user's saved edits) to PNGs.
#pragma once

#include "core/formats/clip_loader.h"
#include "core/keypose/params.h"

#include <string>
#include <vector>

namespace keypose {

// Loads `clipPath`, analyses it, applies the sidecar edits if any, and writes
// "<clipbase>_<frame>.png" (and "sheet.png" with `sheet`) of width x height into `outDir`.
// Creates a QGuiApplication if none exists. Errors go to stderr as "file:line: message";
// returns 0 on success, 1 on failure.
int runThumbnailsCommand(const std::string& clipPath, const std::string& outDir, int width,
    int height, bool sheet, const LoadOptions& loadOptions, const Params& params);

// `keypose-cli thumbnails --library DIR --out OUT`: every analysed clip of an indexed library
// (its keyposes after the library's edits) into OUT/<clip's relative path without extension>/.
// Clips that are missing, failed or not analysed yet are listed on stderr and skipped; returns
// 0 when every analysed clip was rendered, 1 when one failed, 2 when the library is unusable.
int runLibraryThumbnailsCommand(const std::string& libraryDir, const std::string& dbDir,
    const std::string& outDir, int width, int height, bool sheet);

// `keypose-cli thumbnails --align A B [C D] --out DIR [--sheet]` (issue 19): DIR/aligned.png, one
// row per clip and one column per matched keypose (app/align_command's alignment; `mirror` as
// align --mirror). 0, or 1 when a clip cannot be read or the sheet written.
int runAlignedThumbnailsCommand(const std::vector<std::string>& clips, const std::string& outDir,
    int width, int height, bool mirror, const LoadOptions& loadOptions, const Params& params);

} // namespace keypose
