// A library clip's home (issue 15): its data in library.db / cache.db through Library's API —
// edits one row per changed frame, truth merged in one transaction, the note, the library's
// parameters with the clip's overrides, the cached analysis when it is for this very file and
// these parameters, the library-wide role mappings and Library::userDataStamp. A ClipRef with
// a libraryId is used as it is; one without is looked up by its path once (the CLI's clip
// arguments). Never writes a sidecar beside the clip (one place per clip, docs/formats.md).
#pragma once

#include "core/clipdata/clip_home.h"
#include "core/library/library.h"

#include <memory>

namespace keypose::library {

class LibraryHome : public ClipHome {
public:
    explicit LibraryHome(std::shared_ptr<Library> library);

    // The ref of a library row: its absolute path and its id.
    ClipRef refOf(const ClipRow& row) const;
    // The clip's id: ref.libraryId, else the row at ref.path (relative to the root);
    // LibraryError when the library has no such clip.
    std::int64_t idOf(const ClipRef& ref) const;
    const std::shared_ptr<Library>& library() const { return m_library; }

    // Library::load (the library's frame rate and link rules); `params` is not consulted.
    Clip load(const ClipRef& ref, const Params& params) const override;
    Params params(const ClipRef& ref) const override;
    // Library::analysis when the file still has the size and mtime it was indexed with and
    // `params` are the clip's parameters; else nullopt (a damaged or busy cache too).
    std::optional<Analysis> cachedAnalysis(const ClipRef& ref, const Params& params) const override;
    std::string location(const ClipRef& ref, AnnotationKind kind) const override;
    bool isFallback(const ClipRef&, AnnotationKind) const override { return false; }
    KeyposeEdits edits(const ClipRef& ref) const override;
    void changeEdits(const ClipRef& ref, const EditChanges& changes) override;
    std::optional<GroundTruth> truth(const ClipRef& ref) const override;
    void changeTruth(const ClipRef& ref, const std::optional<GroundTruth>& base,
        const std::optional<GroundTruth>& local) override;
    std::string note(const ClipRef& ref) const override;
    void setNote(const ClipRef& ref, const std::string& note) override;
    std::shared_ptr<RoleMappingStore> roleMappings() const override;
    std::uint64_t userDataStamp() const override;

private:
    std::shared_ptr<Library> m_library;
};

} // namespace keypose::library
