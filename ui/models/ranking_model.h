// The ranking table: every candidate in rank order (intensity U, descending), then the keyposes
// added by hand at frames that are not candidates. The keypose column is checkable; checking
// pushes a SetKeyposeCommand on the document's undo stack rather than changing data directly.
#pragma once

#include <QAbstractTableModel>
#include <vector>

namespace keypose::ui {

class KeyposeDocument;

class RankingModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum Column { RankColumn, FrameColumn, TimeColumn, IntensityColumn, ClusterColumn,
                  KeyposeColumn, ColumnCount };
    enum Role {
        FrameRole = Qt::UserRole + 1,  // int: file frame
        CandidateRole,                 // int: index into Analysis::candidates, -1 for manual
        ManualRole,                    // bool: a keypose added at a non-candidate frame
    };

    explicit RankingModel(KeyposeDocument* document, QObject* parent = nullptr);

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
    bool setData(const QModelIndex& index, const QVariant& value, int role) override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;
    Qt::ItemFlags flags(const QModelIndex& index) const override;

    int frameAt(int row) const;
    int rowOfFrame(int frame) const;         // -1 if no row shows it
    int rowOfCandidate(int candidate) const; // -1 if none

private:
    struct Row {
        int frame;
        int candidate;  // -1: manual
    };
    void rebuildAll();
    void onEditsChanged();

    KeyposeDocument* m_document;
    std::vector<Row> m_rows;
    int m_candidateRows = 0;  // rows [0, m_candidateRows) are candidates, the rest manual
};

}  // namespace keypose::ui
