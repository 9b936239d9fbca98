// `keypose-cli index | list | edit | similar | forget | truth | tag`: the library index from the
// command line (docs/library.md). Each returns the process exit code: 2 when the library cannot
// be used.
#pragma once

#include "core/evaluation/truth.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace keypose::library {
class Library;
}

namespace keypose::cli {

struct LibraryOptions {
    std::string dir; // the library folder
    std::string db; // --db: where library.db / cache.db live
    std::string server; // --server: a PostgreSQL connection string (the user data there)
    int jobs = 0; // index: 0 = one per core
    bool progress = true; // index: bar on a terminal
    bool nice = true; // index: workers at nice +10
    std::vector<std::string> params; // index: NAME=VALUE stored as the library's parameters
    bool retry = false; // index: analyse every failed clip again
    int followLinks = -1; // index: 1 --follow-links, 0 --no-follow-links (stored), -1 unchanged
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
    bool excludeClip = false; // no match from the query's own clip
    bool bestPerClip = false; // each clip's nearest keypose only
    // forget
    std::vector<std::string> clips;
    bool allMissing = false;
    // truth
    std::string importPath, truthExportPath; // "<clip>.truth.json" in, out ("-" = stdout)
    bool removeTruth = false;
    // tag (CLIPs in `clips`): tags added and removed, a rating (when `setRating`), a label name
    std::vector<std::string> addTags, removeTags;
    bool setRating = false;
    int rating = 0;
    std::string label;
    // list filters: a tag (any case), a least rating (0: any), a label name ("" any)
    std::string tagFilter;
    int ratingMin = 0;
    std::string labelFilter;
};

int runIndex(const LibraryOptions& o);
// keypose-cli server init URL: the team library's schema on a PostgreSQL server.
int runServerInit(const std::string& url);
int runList(const LibraryOptions& o);
int runEdit(const LibraryOptions& o);
int runSimilar(const LibraryOptions& o);
int runForget(const LibraryOptions& o);
// `keypose-cli tag DIR CLIP… [--add TAG]… [--remove TAG]… [--rating N] [--label NAME]`: curating
// (docs/library.md "Curating"); each option one transaction over every CLIP named; with none,
// prints each clip's rating, label and tags.
int runTag(const LibraryOptions& o);
// `keypose-cli truth DIR CLIP [--import FILE] [--export FILE|-] [--remove]`: a clip's ground
// truth in library.db (docs/formats.md "Ground truth"); with no option, prints it.
int runTruth(const LibraryOptions& o);

} // namespace keypose::cli
