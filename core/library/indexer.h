// The indexer (docs/library.md "Indexing"): Library::index cut into named steps — identify the
// files (scanner.h), plan what needs analysing, drop the results of clips gone, then analyse on
// a pool of low-priority workers while this thread writes their results in batches (one writer
// per process, one transaction per batch). Resumable: a killed run continues where it stopped.
#pragma once

#include "core/keypose/params.h"
#include "core/library/library_types.h"
#include "core/library/store.h"

#include <string>

namespace keypose::library {

struct LibraryState;

IndexSummary runIndex(LibraryState& state, const IndexOptions& options);

// The key a clip's stored analysis must carry to be current: the analysis version, the file's
// content hash, its companion files' stamps, the parameters and the library's role mappings.
std::string analysisKey(const LibraryState& state, const StoredClip& clip, const Params& params);

} // namespace keypose::library
