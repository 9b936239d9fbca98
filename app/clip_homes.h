// Where the command line's clip arguments keep their data (issue 15): a folder home (the clip's
// folder, or --truth-dir for ground truth) and, with --library, the library's home. `eval` and
// `compare` find a clip's ground truth here: the library's when it holds the clip and has truth
// stored for it, else "<clip>.truth.json" in the truth folder or beside the clip.
#pragma once

#include "core/clipdata/folder_home.h"
#include "core/library/library_home.h"

#include <memory>
#include <optional>
#include <string>

namespace keypose::cli {

class ClipHomes {
public:
    // Throws LibraryError when `libraryDir` is given but is not an indexed library.
    ClipHomes(std::string truthDir, const std::string& libraryDir = {},
        const std::string& dbDir = {}, LoadOptions load = {});
    // The same, or null after printing why on stderr.
    static std::unique_ptr<ClipHomes> open(std::string truthDir, const std::string& libraryDir,
        const std::string& dbDir, LoadOptions load = {});

    const FolderHome& folder() const { return m_folder; }
    // A clip argument's ref (its .asf when --asf was given).
    ClipRef refOf(const std::string& clipPath) const;
    // Fills `where` with the place it came from or, when nothing was found, the file looked for.
    std::optional<GroundTruth> findTruth(const std::string& clipPath, std::string& where) const;

private:
    FolderHome m_folder;
    std::unique_ptr<library::LibraryHome> m_library;
};

} // namespace keypose::cli
