#include "ui/library/library_edits_backend.h"

#include <QDir>
#include <stdexcept>

namespace keypose::ui {

LibraryEditsBackend::LibraryEditsBackend(std::shared_ptr<library::Library> library, QString root)
    : m_library(std::move(library))
    , m_root(std::move(root))
{
}

std::int64_t LibraryEditsBackend::clipId(const QString& clipPath) const
{
    const QString rel = QDir(m_root).relativeFilePath(clipPath);
    const std::optional<library::ClipRow> row = m_library->files().clipByPath(rel.toStdString());
    if (!row)
        throw std::runtime_error(QStringLiteral("%1 is not a clip of the library %2")
                                     .arg(rel, QDir::toNativeSeparators(m_root))
                                     .toStdString());
    return row->id;
}

QString LibraryEditsBackend::location(const QString& clipPath) const
{
    return QStringLiteral("%1 (library database)")
        .arg(QDir::toNativeSeparators(
            QDir(QString::fromStdString(m_library->location().dbDir)).filePath(
                QStringLiteral("library.db"))));
}

KeyposeEdits LibraryEditsBackend::load(const QString& clipPath) const
{
    return m_library->edits(clipId(clipPath));
}

void LibraryEditsBackend::save(const QString& clipPath, const std::string&,
                               const EditChanges& changes)
{
    // One transaction, one row per changed frame: another writer's frames stay (issue 14).
    m_library->changeOverrides(clipId(clipPath), changes);
}

}  // namespace keypose::ui
