// The ranking table view: single-row selection; K toggles the selected row's keypose, Delete
// removes it (through the model, i.e. as undoable commands).
#pragma once

#include <QTableView>

namespace keypose::ui {

class RankingView : public QTableView {
    Q_OBJECT
public:
    explicit RankingView(QWidget* parent = nullptr);
    int selectedRow() const;  // -1 if none
    void selectRow(int row);  // scrolls to it; -1 clears
    // Columns are fitted to their contents when the model is reset (a new analysis), not on
    // every edit: with an hour's 27,000 rows ResizeToContents measured rows on each toggle.
    void setModel(QAbstractItemModel* model) override;

signals:
    void rowSelected(int row);  // by the user or selectRow(); -1 when cleared

protected:
    void keyPressEvent(QKeyEvent* event) override;
    void selectionChanged(const QItemSelection& selected,
                          const QItemSelection& deselected) override;
};

}  // namespace keypose::ui
