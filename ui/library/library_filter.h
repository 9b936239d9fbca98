// What the library shows: a QSortFilterProxyModel over LibraryModel with the window's filters
// (text in name, path or tags, duration and keypose-count ranges, format, edited only, problems
// only, a folder of the tree, rating ≥ N, colour label, tag, has ground truth, has a note) and
// sorting by any column on its SortRole. Its row order is the order that next / previous clip
// walks.
#pragma once

#include "core/library/library.h"

#include <QSortFilterProxyModel>
#include <QString>
#include <cstdint>
#include <limits>

namespace keypose::ui {

struct LibraryFilter {
    QString text;             // case-insensitive substring of the relative path or of a tag
    double minDuration = 0;   // seconds, inclusive
    double maxDuration = std::numeric_limits<double>::infinity();
    int minKeyposes = 0;      // inclusive; rows not analysed yet pass only when minKeyposes == 0
    int maxKeyposes = std::numeric_limits<int>::max();
    QString format;           // empty: all
    bool editedOnly = false;
    bool problemsOnly = false;
    QString folder;           // '/' separated, relative to the root; empty: everything
    // Curating (issue 17).
    int minRating = 0;        // stars, inclusive
    int label = -1;           // a library::ColourLabel; -1: any
    QString tag;              // a tag, any case; empty: any
    bool truthOnly = false;   // clips with ground truth
    bool notesOnly = false;   // clips with a note

    bool operator==(const LibraryFilter&) const = default;
};

class LibraryFilterModel : public QSortFilterProxyModel {
    Q_OBJECT
public:
    explicit LibraryFilterModel(QObject* parent = nullptr);

    void setFilter(const LibraryFilter& filter);
    const LibraryFilter& filter() const { return m_filter; }

    // The clip `steps` rows after (negative: before) `id` in the shown order; -1 at either end
    // or when `id` is not shown.
    std::int64_t neighbour(std::int64_t id, int steps) const;
    QModelIndex indexOfId(std::int64_t id) const;  // column 0; invalid when not shown
    std::int64_t idAt(int row) const;              // -1 when out of range
    const library::ClipRow* clipAt(int row) const; // nullptr when out of range

protected:
    bool filterAcceptsRow(int sourceRow, const QModelIndex& sourceParent) const override;

private:
    LibraryFilter m_filter;
};

}  // namespace keypose::ui
