// A clip's data in its folder (docs/formats.md "Edits", "Ground truth"): `<clip>.keypose.json`
// and `<clip>.truth.json` beside the clip. When the clip's folder is not writable, both go to
// the one per-user scheme (core/clipdata/per_user): `<root>/<clip name>-<XXH3 of its absolute
// path>.keypose.json` / `.truth.json`, default root perUserAnnotationFolder(). Reading in a
// read-only folder looks at the per-user file, then at a file of an older scheme (`legacyPath`,
// the GUI's former SHA-1 names under Qt's AppDataLocation: read, never written — the first save
// writes the new place with it merged in), then at a file shipped beside the clip.
#pragma once

#include "core/clipdata/clip_home.h"

#include <functional>
#include <memory>
#include <string>

namespace keypose {

struct FolderHomeOptions {
    std::string perUserRoot; // default perUserAnnotationFolder()
    // Whether a folder can be written (default: access(W_OK | X_OK)); tests pretend.
    std::function<bool(const std::string& folder)> writable;
    // The file an older per-user scheme kept this clip's annotation in, or "" (migration).
    std::function<std::string(const std::string& clipPath, AnnotationKind kind)> legacyPath;
    std::shared_ptr<RoleMappingStore> mappings; // role mappings remembered per skeleton
    Params params; // the parameters its clips are analysed with
    std::string truthFolder; // truth read from (and written to) this folder instead of beside
    LoadOptions load; // how its clips are read (limits; ClipRef::asfPath and Params::fps win)
};

class FolderHome : public ClipHome {
public:
    explicit FolderHome(FolderHomeOptions options = {});

    Clip load(const ClipRef& ref, const Params& params) const override;
    Params params(const ClipRef&) const override { return m_options.params; }
    std::optional<Analysis> cachedAnalysis(const ClipRef&, const Params&) const override
    {
        return std::nullopt;
    }
    std::string location(const ClipRef& ref, AnnotationKind kind) const override;
    bool isFallback(const ClipRef& ref, AnnotationKind kind) const override;
    KeyposeEdits edits(const ClipRef& ref) const override;
    void changeEdits(const ClipRef& ref, const EditChanges& changes) override;
    std::optional<GroundTruth> truth(const ClipRef& ref) const override;
    void changeTruth(const ClipRef& ref, const std::optional<GroundTruth>& base,
        const std::optional<GroundTruth>& local) override;
    std::string note(const ClipRef&) const override { return {}; }
    // A folder keeps no notes: std::runtime_error.
    void setNote(const ClipRef& ref, const std::string& note) override;
    std::shared_ptr<RoleMappingStore> roleMappings() const override { return m_options.mappings; }
    std::uint64_t userDataStamp() const override { return 0; }

    // The usual place beside the clip, and the per-user one.
    std::string besidePath(const std::string& clipPath, AnnotationKind kind) const;
    std::string perUserPath(const std::string& clipPath, AnnotationKind kind) const;
    // The file an annotation is read from now ("" when there is none).
    std::string readPath(const std::string& clipPath, AnnotationKind kind) const;

private:
    void prepareWrite(const std::string& clipPath, AnnotationKind kind) const;

    FolderHomeOptions m_options;
    std::string m_privateBase; // the /tmp base when the default root lives there
};

} // namespace keypose
