// The clip view's ground-truth backend for a clip opened from a library: its truth lives in the
// library's database (library.db, table `truth`, schema 3), one transaction per save; no
// `<clip>.truth.json` is written beside the clip (one place per clip, docs/formats.md).
#pragma once

#include "ui/library/library_edits_backend.h"
#include "ui/session/truth_store.h"

namespace keypose::ui {

class LibraryTruthBackend : public TruthBackend {
public:
    LibraryTruthBackend(std::shared_ptr<library::Library> library, QString root);

    QString location(const QString& clipPath) const override;
    bool isFallback(const QString&) const override { return false; }
    std::optional<GroundTruth> load(const QString& clipPath) const override;
    // Library::changeTruth: the merge with another writer's marks in one write transaction.
    void save(const QString& clipPath, const std::optional<GroundTruth>& base,
              const std::optional<GroundTruth>& truth) override;

private:
    std::shared_ptr<library::Library> m_library;
    LibraryEditsBackend m_clips; // the clip id by path and the database's name, shared
};

} // namespace keypose::ui
