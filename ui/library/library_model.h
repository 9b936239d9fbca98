// The library's clips as a table model: plain library::ClipRow values held in memory (a few
// thousand rows is nothing; no QSqlQueryModel, the indexer writes to the database meanwhile).
// One row per clip, columns as the table shows them; the grid shows column 0 with its roles.
#pragma once

#include "core/library/library.h"

#include <QAbstractTableModel>
#include <QColor>
#include <QHash>
#include <vector>

namespace keypose::ui {

class LibraryModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum Column {
        PathColumn, FormatColumn, FramesColumn, FpsColumn, DurationColumn, JointsColumn,
        LayoutColumn, KeyposesColumn, EditedColumn, ProblemsColumn,
        RatingColumn, LabelColumn, TagsColumn, ColumnCount  // curating (issue 17)
    };
    enum Role {
        ClipIdRole = Qt::UserRole + 1,  // qint64
        NameRole,                       // QString: file name without folders
        FolderRole,                     // QString: relPath's folder, '/' separated, "" at the root
        KeyposesRole,                   // QList<int>: keyposes after edits, time order
        KeyposeCountRole,               // int
        DurationRole,                   // double seconds
        EditedRole,                     // bool
        ProblemRole,                    // QString: error text, empty when fine
        MissingRole,                    // bool
        AnalysedRole,                   // bool
        SortRole,                       // the column's value for sorting (numbers as numbers)
        RatingRole,                     // int 0–5
        LabelRole,                      // int: library::ColourLabel
        TagsRole,                       // QStringList
    };

    explicit LibraryModel(QObject* parent = nullptr);

    void setClips(std::vector<library::ClipRow> clips);  // resets the model
    // Inserts or replaces the row with `clip.id` (the indexer's clipDone, an edit).
    void upsertClip(const library::ClipRow& clip);
    void removeClip(std::int64_t id);
    // Keyposes after an edit in the clip view: shown at once, before the indexer says anything.
    void setKeyposes(std::int64_t id, const std::vector<int>& keyposes, bool edited);

    const std::vector<library::ClipRow>& clips() const { return m_clips; }
    const library::ClipRow* clipAt(int row) const;
    const library::ClipRow* clipById(std::int64_t id) const;
    int rowOfId(std::int64_t id) const;  // -1 when absent

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;
    Qt::ItemFlags flags(const QModelIndex& index) const override;

    static QString nameOf(const library::ClipRow& clip);
    // "★★★☆☆" for 3 of 5; the label's name and its colour (invalid for none) as tiles draw it.
    static QString starsText(int rating);
    static QString labelText(library::ColourLabel label);
    static QColor labelColour(library::ColourLabel label);
    static QString tagsText(const library::ClipRow& clip); // "a, b"
    static QString folderOf(const library::ClipRow& clip);

private:
    void rebuildIndex();

    std::vector<library::ClipRow> m_clips;
    QHash<qint64, int> m_rowOfId;
};

}  // namespace keypose::ui
