// The generated demo clip's home: its data lives in memory only (nothing on disk to write to;
// File ▸ Save Edits As… is the way to keep its edits). load() generates makeDemoClip().
#pragma once

#include "core/clipdata/clip_home.h"

#include <mutex>

namespace keypose {

class DemoHome : public ClipHome {
public:
    Clip load(const ClipRef& ref, const Params& params) const override;
    Params params(const ClipRef&) const override { return {}; }
    std::optional<Analysis> cachedAnalysis(const ClipRef&, const Params&) const override
    {
        return std::nullopt;
    }
    std::string location(const ClipRef&, AnnotationKind) const override { return {}; }
    bool isFallback(const ClipRef&, AnnotationKind) const override { return false; }
    KeyposeEdits edits(const ClipRef& ref) const override;
    void changeEdits(const ClipRef& ref, const EditChanges& changes) override;
    std::optional<GroundTruth> truth(const ClipRef& ref) const override;
    void changeTruth(const ClipRef& ref, const std::optional<GroundTruth>& base,
        const std::optional<GroundTruth>& local) override;
    std::string note(const ClipRef& ref) const override;
    void setNote(const ClipRef& ref, const std::string& note) override;
    std::shared_ptr<RoleMappingStore> roleMappings() const override { return nullptr; }
    std::uint64_t userDataStamp() const override { return 0; }

private:
    mutable std::mutex m_mutex;
    KeyposeEdits m_edits;
    std::optional<GroundTruth> m_truth;
    std::string m_note;
};

} // namespace keypose
