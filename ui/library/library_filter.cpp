#include "ui/library/library_filter.h"

#include "ui/library/library_model.h"

namespace keypose::ui {

LibraryFilterModel::LibraryFilterModel(QObject* parent)
    : QSortFilterProxyModel(parent)
{
    setSortRole(LibraryModel::SortRole);
    setSortCaseSensitivity(Qt::CaseInsensitive);
    setSortLocaleAware(false);
    // Rows that change (an edit, the indexer) move to their sorted place and are re-filtered.
    setDynamicSortFilter(true);
}

void LibraryFilterModel::setFilter(const LibraryFilter& filter)
{
    if (filter == m_filter)
        return;
    m_filter = filter;
    invalidateFilter();
}

bool LibraryFilterModel::filterAcceptsRow(int sourceRow, const QModelIndex& sourceParent) const
{
    const auto* model = qobject_cast<const LibraryModel*>(sourceModel());
    const library::ClipRow* c = model ? model->clipAt(sourceRow) : nullptr;
    if (!c || sourceParent.isValid())
        return false;
    const LibraryFilter& f = m_filter;
    if (f.problemsOnly && c->problem.empty() && !c->missing)
        return false;
    if (f.editedOnly && !c->edited)
        return false;
    if (!f.format.isEmpty() && QString::fromStdString(c->format) != f.format)
        return false;
    if (!f.folder.isEmpty()) {
        const QString path = QString::fromStdString(c->relPath);
        if (!path.startsWith(f.folder + QLatin1Char('/')))
            return false;
    }
    // The duration as the tile and the table show it (one decimal, LibraryModel): a clip shown
    // as "30.0 s" is inside a 10–30 s filter even when it lasts 30.04 s (issue 15).
    const double duration = QString::number(c->duration, 'f', 1).toDouble();
    if (duration < f.minDuration || duration > f.maxDuration)
        return false;
    const int count = int(c->keyposes.size());
    if (count < f.minKeyposes || count > f.maxKeyposes)
        return false;
    if (c->rating < f.minRating)
        return false;
    if (f.label >= 0 && int(c->label) != f.label)
        return false;
    if (f.truthOnly && !c->hasTruth)
        return false;
    if (f.notesOnly && c->note.empty())
        return false;
    const auto hasTag = [c](const QString& text, bool whole) {
        for (const std::string& t : c->tags) {
            const QString tag = QString::fromStdString(t);
            if (whole ? tag.compare(text, Qt::CaseInsensitive) == 0
                      : tag.contains(text, Qt::CaseInsensitive))
                return true;
        }
        return false;
    };
    if (!f.tag.isEmpty() && !hasTag(f.tag.trimmed(), true))
        return false;
    if (!f.text.isEmpty()
        && !QString::fromStdString(c->relPath).contains(f.text, Qt::CaseInsensitive)
        && !hasTag(f.text, false))
        return false;
    return true;
}

QModelIndex LibraryFilterModel::indexOfId(std::int64_t id) const
{
    const auto* model = qobject_cast<const LibraryModel*>(sourceModel());
    if (!model)
        return {};
    const int row = model->rowOfId(id);
    return row < 0 ? QModelIndex() : mapFromSource(model->index(row, 0));
}

std::int64_t LibraryFilterModel::idAt(int row) const
{
    if (row < 0 || row >= rowCount())
        return -1;
    return index(row, 0).data(LibraryModel::ClipIdRole).toLongLong();
}

std::int64_t LibraryFilterModel::neighbour(std::int64_t id, int steps) const
{
    const QModelIndex at = indexOfId(id);
    return at.isValid() ? idAt(at.row() + steps) : -1;
}

}  // namespace keypose::ui

namespace keypose::ui {

const library::ClipRow* LibraryFilterModel::clipAt(int row) const
{
    const auto* model = qobject_cast<const LibraryModel*>(sourceModel());
    if (!model || row < 0 || row >= rowCount())
        return nullptr;
    return model->clipAt(mapToSource(index(row, 0)).row());
}

}  // namespace keypose::ui
