#include "core/clipdata/folder_home.h"

#include "core/clipdata/per_user.h"
#include "core/formats/clip_writer.h"

#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace fs = std::filesystem;

namespace keypose {

namespace {

std::string absoluteOf(const std::string& path)
{
    std::error_code ec;
    const fs::path abs = fs::absolute(path, ec);
    return (ec ? fs::path(path) : abs).lexically_normal().string();
}

bool exists(const std::string& path)
{
    std::error_code ec;
    return !path.empty() && fs::exists(path, ec);
}

const char* suffixOf(AnnotationKind kind)
{
    return kind == AnnotationKind::Edits ? ".keypose.json" : ".truth.json";
}

} // namespace

FolderHome::FolderHome(FolderHomeOptions options)
    : m_options(std::move(options))
{
    if (m_options.perUserRoot.empty()) {
        const PerUserBase base = perUserBase();
        m_options.perUserRoot = (fs::path(base.folder) / "annotations").string();
        m_privateBase = base.privateBase;
    }
    if (!m_options.writable)
        m_options.writable
            = [](const std::string& folder) { return ::access(folder.c_str(), W_OK | X_OK) == 0; };
}

Clip FolderHome::load(const ClipRef& ref, const Params& params) const
{
    LoadOptions options = m_options.load;
    if (!ref.asfPath.empty())
        options.asfPath = ref.asfPath;
    if (params.fps > 0)
        options.fps = params.fps;
    return loadClip(ref.path, options);
}

std::string FolderHome::besidePath(const std::string& clipPath, AnnotationKind kind) const
{
    if (kind == AnnotationKind::Edits)
        return sidecarPath(clipPath);
    return truthPathFor(clipPath, m_options.truthFolder);
}

std::string FolderHome::perUserPath(const std::string& clipPath, AnnotationKind kind) const
{
    // Keyed by the absolute path; the clip's name in front keeps the folder readable.
    const std::string absolute = absoluteOf(clipPath);
    return (fs::path(m_options.perUserRoot)
        / (fs::path(absolute).filename().string() + "-" + xxh3Hex(absolute) + suffixOf(kind)))
        .string();
}

bool FolderHome::isFallback(const ClipRef& ref, AnnotationKind kind) const
{
    if (ref.isDemo())
        return false;
    const std::string beside = besidePath(ref.path, kind);
    const fs::path folder = fs::path(absoluteOf(beside)).parent_path();
    return !m_options.writable(folder.string());
}

std::string FolderHome::location(const ClipRef& ref, AnnotationKind kind) const
{
    if (ref.isDemo())
        return {};
    return isFallback(ref, kind) ? perUserPath(ref.path, kind) : besidePath(ref.path, kind);
}

std::string FolderHome::readPath(const std::string& clipPath, AnnotationKind kind) const
{
    const ClipRef ref { clipPath };
    // A truth folder named on purpose (`eval --truth DIR`) is the only place looked at.
    const bool named = kind == AnnotationKind::Truth && !m_options.truthFolder.empty();
    if (!isFallback(ref, kind) || named) {
        const std::string beside = besidePath(clipPath, kind);
        return exists(beside) ? beside : std::string();
    }
    // Read-only folder: this scheme's file, then an older scheme's (migration), then one
    // shipped beside the clip.
    std::string candidates[] = { perUserPath(clipPath, kind),
        m_options.legacyPath ? m_options.legacyPath(absoluteOf(clipPath), kind) : std::string(),
        besidePath(clipPath, kind) };
    for (std::string& path : candidates)
        if (exists(path))
            return path;
    return {};
}

KeyposeEdits FolderHome::edits(const ClipRef& ref) const
{
    if (ref.isDemo())
        return {};
    const std::string path = readPath(ref.path, AnnotationKind::Edits);
    return path.empty() ? KeyposeEdits {} : loadEdits(path);
}

std::optional<GroundTruth> FolderHome::truth(const ClipRef& ref) const
{
    if (ref.isDemo())
        return std::nullopt;
    const std::string path = readPath(ref.path, AnnotationKind::Truth);
    if (path.empty())
        return std::nullopt;
    return loadTruth(path);
}

void FolderHome::prepareWrite(const std::string& clipPath, AnnotationKind kind) const
{
    const ClipRef ref { clipPath };
    if (isFallback(ref, kind))
        makePerUserFolder(m_options.perUserRoot, m_privateBase);
    const fs::path folder = fs::path(absoluteOf(location(ref, kind))).parent_path();
    if (!m_options.writable(folder.string()) && !isFallback(ref, kind))
        throw std::runtime_error("the folder " + folder.string() + " is read-only");
}

void FolderHome::changeEdits(const ClipRef& ref, const EditChanges& changes)
{
    if (ref.isDemo())
        throw std::runtime_error("the demo clip has no folder");
    prepareWrite(ref.path, AnnotationKind::Edits);
    // The file as it is now (another window or a script may have written it since it was
    // read): only the changed frames are replaced. A file that no longer parses is replaced.
    KeyposeEdits edits;
    try {
        edits = this->edits(ref);
    } catch (const std::exception&) {
    }
    applyChanges(edits, changes);
    const std::string path = location(ref, AnnotationKind::Edits);
    try {
        writeFileAtomically(path, editsToJsonText(ref.name(), edits));
    } catch (const std::exception& e) {
        const std::string folder = fs::path(absoluteOf(path)).parent_path().string();
        if (::access(folder.c_str(), W_OK | X_OK) != 0)
            throw std::runtime_error("the folder " + folder + " is read-only");
        throw;
    }
}

void FolderHome::changeTruth(const ClipRef& ref, const std::optional<GroundTruth>& base,
    const std::optional<GroundTruth>& local)
{
    if (ref.isDemo())
        throw std::runtime_error("the demo clip has no folder");
    const std::string path = location(ref, AnnotationKind::Truth);
    const bool fallback = isFallback(ref, AnnotationKind::Truth);
    // The file as it is now: another window or a script may have marked frames since.
    std::optional<GroundTruth> now = base;
    try {
        now = truth(ref);
    } catch (const std::exception&) { // no longer parses: replaced by this writer's truth
    }
    const std::optional<GroundTruth> merged = mergeTruth(base, local, now);
    if (merged) {
        if (const std::string why = truthProblem(*merged); !why.empty())
            throw std::runtime_error(why);
    }
    std::error_code ec;
    if (!merged) {
        if (exists(path) && !fs::remove(path, ec))
            throw std::runtime_error("cannot remove " + path);
        if (fallback && m_options.legacyPath) {
            // The older scheme's file would be read again: the user removed every mark.
            const std::string old
                = m_options.legacyPath(absoluteOf(ref.path), AnnotationKind::Truth);
            if (exists(old) && !fs::remove(old, ec))
                throw std::runtime_error("cannot remove " + old);
        }
        if (fallback && exists(besidePath(ref.path, AnnotationKind::Truth)))
            throw std::runtime_error("the ground truth shipped beside the clip ("
                + besidePath(ref.path, AnnotationKind::Truth)
                + ") is read-only; a clip with no marks cannot be stored over it");
        return;
    }
    prepareWrite(ref.path, AnnotationKind::Truth);
    const std::string folder = fs::path(absoluteOf(path)).parent_path().string();
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw std::runtime_error("the folder " + folder + " is read-only");
    saveTruth(path, *merged); // temp file + rename: atomic
}

void FolderHome::setNote(const ClipRef& ref, const std::string&)
{
    throw std::runtime_error(ref.name() + ": notes are kept only in a library");
}

} // namespace keypose
