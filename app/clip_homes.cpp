#include "app/clip_homes.h"

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace keypose::cli {

namespace {

FolderHomeOptions folderOptions(std::string truthDir, LoadOptions load)
{
    FolderHomeOptions options;
    options.truthFolder = std::move(truthDir);
    options.load = std::move(load);
    return options;
}

} // namespace

ClipHomes::ClipHomes(
    std::string truthDir, const std::string& libraryDir, const std::string& dbDir, LoadOptions load)
    : m_folder(folderOptions(std::move(truthDir), std::move(load)))
{
    if (libraryDir.empty())
        return;
    const library::Location loc = library::locate(libraryDir, dbDir);
    if (!fs::exists(fs::path(loc.dbDir) / "library.db"))
        throw library::LibraryError(libraryDir
            + ": error: not an indexed library (no library.db in " + loc.dbDir
            + "; run 'keypose-cli index " + libraryDir + "')");
    m_library = std::make_unique<library::LibraryHome>(library::Library::open(libraryDir, dbDir));
}

std::unique_ptr<ClipHomes> ClipHomes::open(
    std::string truthDir, const std::string& libraryDir, const std::string& dbDir, LoadOptions load)
{
    try {
        return std::make_unique<ClipHomes>(std::move(truthDir), libraryDir, dbDir, std::move(load));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keypose-cli: %s\n", e.what());
        return nullptr;
    }
}

ClipRef ClipHomes::refOf(const std::string& clipPath) const
{
    return ClipRef(clipPath);
}

std::optional<GroundTruth> ClipHomes::findTruth(
    const std::string& clipPath, std::string& where) const
{
    const ClipRef ref = refOf(clipPath);
    if (m_library) {
        std::optional<std::int64_t> id;
        try {
            id = m_library->idOf(ref);
        } catch (const library::LibraryError&) { // not a clip of the library: the folder's
        }
        if (id)
            if (auto t = m_library->truth(ClipRef(clipPath, id))) {
                const std::optional<library::ClipRow> row = m_library->library()->clip(*id);
                where = m_library->library()->location().dbDir + "/library.db ("
                    + (row ? row->relPath : clipPath) + ")";
                return t;
            }
    }
    // A 255-byte clip name: its truth file name is too long to exist (readPath finds none).
    where = m_folder.readPath(clipPath, AnnotationKind::Truth);
    if (where.empty()) {
        where = m_folder.besidePath(clipPath, AnnotationKind::Truth);
        return std::nullopt;
    }
    return loadTruth(where);
}

} // namespace keypose::cli
