// `keypose-cli index | list | edit | similar | forget`: the library index from the command line
// (docs/library.md). Each returns the process exit code: 2 when the library cannot be used.
#pragma once

#include <string>
#include <vector>

namespace keypose::cli {

struct LibraryOptions {
    std::string dir; // the library folder
    std::string db; // --db: where library.db / cache.db live
    int jobs = 0; // index: 0 = one per core
    bool progress = true; // index: bar on a terminal
    bool nice = true; // index: workers at nice +10
    std::vector<std::string> params; // index: NAME=VALUE stored as the library's parameters
    std::string json; // list/similar: "" none, "-" stdout
    // edit
    std::string clip;
    std::vector<int> add, remove;
    bool reset = false;
    std::string exportPath; // "-" = beside the clip
    std::string script; // lines "CLIP +F|-F|reset", one transaction each
    // similar
    std::string query; // CLIP:FRAME
    int top = 20;
    bool mirror = false;
    // forget
    std::vector<std::string> clips;
    bool allMissing = false;
};

int runIndex(const LibraryOptions& o);
int runList(const LibraryOptions& o);
int runEdit(const LibraryOptions& o);
int runSimilar(const LibraryOptions& o);
int runForget(const LibraryOptions& o);

} // namespace keypose::cli
