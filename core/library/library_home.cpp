#include "core/library/library_home.h"

#include <filesystem>
#include <sys/stat.h>

namespace fs = std::filesystem;

namespace keypose::library {

namespace {

bool sameParams(const Params& a, const Params& b)
{
    return a.list() == b.list() && a.roleMap == b.roleMap;
}

} // namespace

LibraryHome::LibraryHome(std::shared_ptr<Library> library)
    : m_library(std::move(library))
{
}

ClipRef LibraryHome::refOf(const ClipRow& row) const
{
    return ClipRef(m_library->absolutePath(row), row.id);
}

std::int64_t LibraryHome::idOf(const ClipRef& ref) const
{
    if (ref.libraryId)
        return *ref.libraryId;
    std::error_code ec;
    const fs::path abs = fs::weakly_canonical(fs::absolute(ref.path), ec);
    const fs::path rel
        = fs::relative(ec ? fs::absolute(ref.path) : abs, m_library->location().root, ec);
    if (!ec && !rel.empty() && *rel.begin() != "..")
        if (const std::optional<ClipRow> row = m_library->files().clipByPath(rel.generic_string()))
            return row->id;
    throw LibraryError(
        ref.path + ": error: not a clip of the library " + m_library->location().root);
}

Clip LibraryHome::load(const ClipRef& ref, const Params&) const
{
    return m_library->load(idOf(ref));
}

Params LibraryHome::params(const ClipRef& ref) const
{
    return m_library->clipParams(idOf(ref));
}

std::optional<Analysis> LibraryHome::cachedAnalysis(const ClipRef& ref, const Params& params) const
{
    try {
        const std::int64_t id = idOf(ref);
        const std::optional<ClipRow> row = m_library->clip(id);
        if (!row || !sameParams(params, m_library->clipParams(id)))
            return std::nullopt;
        // Only for the file the row describes: one changed since it was indexed is analysed.
        struct stat st { };
        const std::string path = m_library->absolutePath(*row);
        if (path.empty() || ::stat(path.c_str(), &st) != 0 || st.st_size != row->size
            || std::int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec != row->mtimeNs)
            return std::nullopt;
        return m_library->analysis(id);
    } catch (const std::exception&) { // a damaged or busy cache: analyse instead
        return std::nullopt;
    }
}

std::string LibraryHome::location(const ClipRef&, AnnotationKind) const
{
    return (fs::path(m_library->location().dbDir) / "library.db").string() + " (library database)";
}

KeyposeEdits LibraryHome::edits(const ClipRef& ref) const
{
    return m_library->edits(idOf(ref));
}

void LibraryHome::changeEdits(const ClipRef& ref, const EditChanges& changes)
{
    // One transaction, one row per changed frame: another writer's frames stay (issue 14).
    m_library->changeOverrides(idOf(ref), changes);
}

std::optional<GroundTruth> LibraryHome::truth(const ClipRef& ref) const
{
    return m_library->truth(idOf(ref));
}

void LibraryHome::changeTruth(const ClipRef& ref, const std::optional<GroundTruth>& base,
    const std::optional<GroundTruth>& local)
{
    m_library->changeTruth(idOf(ref), base, local); // the merge in one write transaction
}

std::string LibraryHome::note(const ClipRef& ref) const
{
    const std::optional<ClipRow> row = m_library->clip(idOf(ref));
    return row ? row->note : std::string();
}

void LibraryHome::setNote(const ClipRef& ref, const std::string& note)
{
    m_library->setNote(idOf(ref), note);
}

std::shared_ptr<RoleMappingStore> LibraryHome::roleMappings() const
{
    return m_library->roleMappings();
}

std::uint64_t LibraryHome::userDataStamp() const
{
    return m_library->userDataStamp();
}

} // namespace keypose::library
