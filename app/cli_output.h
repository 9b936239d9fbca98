// What the CLI commands print and write alike (`eval`, `compare`): the JSON output file, one
// clip's error message, the reconstruction figures. Shared here so that no command includes
// another (issue 15).
#pragma once

#include "core/evaluation/reconstruction.h"

#include <nlohmann/json.hpp>
#include <string>

namespace keypose::cli {

// Inside a catch block for one clip: the message of the exception being handled, as
// "file:line:column: error: …" (ParseError), "CLIP: error: …" (AnalysisError) or its what().
std::string currentClipError(const std::string& clipPath);

// {"mean": …, "max": …, "velocity": …} (null figures when nothing was rebuilt: no keypose).
nlohmann::json reconstructionJson(const ReconstructionError& error);

// Writes `doc` to `path` ("-" = stdout); 0, or 1 with "PATH: error: …" on stderr.
int writeJsonOutput(const nlohmann::json& doc, const std::string& path);

} // namespace keypose::cli
