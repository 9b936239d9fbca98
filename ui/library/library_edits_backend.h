// The clip view's edits backend for a clip opened from a library: its edits live in the
// library's database (library.db), one transaction per save, found by the clip's path relative
// to the library's root. The clip's sidecar is not written (one place per clip, docs/formats.md).
#pragma once

#include "core/library/library.h"
#include "ui/session/edits_store.h"

#include <memory>

namespace keypose::ui {

class LibraryEditsBackend : public EditsBackend {
public:
    LibraryEditsBackend(std::shared_ptr<library::Library> library, QString root);

    QString location(const QString& clipPath) const override;
    bool isFallback(const QString&) const override { return false; }
    KeyposeEdits load(const QString& clipPath) const override;
    void save(const QString& clipPath, const std::string& clipName,
              const EditChanges& changes) override;

    // The library clip at `clipPath`; throws std::runtime_error when the library has none.
    std::int64_t clipId(const QString& clipPath) const;

private:
    std::shared_ptr<library::Library> m_library;
    QString m_root;
};

}  // namespace keypose::ui
