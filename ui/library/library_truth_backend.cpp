#include "ui/library/library_truth_backend.h"

namespace keypose::ui {

LibraryTruthBackend::LibraryTruthBackend(std::shared_ptr<library::Library> library, QString root)
    : m_library(library), m_clips(std::move(library), std::move(root))
{
}

QString LibraryTruthBackend::location(const QString& clipPath) const
{
    return m_clips.location(clipPath);
}

std::optional<GroundTruth> LibraryTruthBackend::load(const QString& clipPath) const
{
    return m_library->truth(m_clips.clipId(clipPath));
}

void LibraryTruthBackend::save(const QString& clipPath, const std::optional<GroundTruth>& base,
                               const std::optional<GroundTruth>& truth)
{
    m_library->changeTruth(m_clips.clipId(clipPath), base, truth); // one transaction
}

} // namespace keypose::ui
