// `keypose-cli demo-library OUT`: writes the generated demo library (core/demo/demo_library.h).
#pragma once

#include <string>

namespace keypose::cli {

// Writes every demo clip with its truth into `dir` (always, or only when it is not current with
// `onlyIfStale`). Prints what it did; returns the exit code (0, or 1 on an I/O error).
int runDemoLibrary(const std::string& dir, bool onlyIfStale);

} // namespace keypose::cli
