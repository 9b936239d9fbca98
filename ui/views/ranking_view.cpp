#include "ui/views/ranking_view.h"

#include "ui/models/ranking_model.h"

#include <QHeaderView>
#include <QKeyEvent>

namespace keypose::ui {

RankingView::RankingView(QWidget* parent) : QTableView(parent)
{
    setSelectionBehavior(SelectRows);
    setSelectionMode(SingleSelection);
    setAlternatingRowColors(true);
    setShowGrid(false);
    setWordWrap(false);
    setEditTriggers(NoEditTriggers);
    verticalHeader()->setVisible(false);
    verticalHeader()->setDefaultSectionSize(fontMetrics().height() + 6);
    horizontalHeader()->setHighlightSections(false);
    horizontalHeader()->setStretchLastSection(true);
    horizontalHeader()->setSectionResizeMode(QHeaderView::Interactive);
    horizontalHeader()->setResizeContentsPrecision(500); // rows sampled to fit a column
}

void RankingView::setModel(QAbstractItemModel* model)
{
    if (QAbstractItemModel* old = this->model())
        disconnect(old, nullptr, this, nullptr);
    QTableView::setModel(model);
    if (!model)
        return;
    const auto fit = [this] { resizeColumnsToContents(); };
    connect(model, &QAbstractItemModel::modelReset, this, fit);
    connect(model, &QAbstractItemModel::rowsInserted, this, fit); // manual rows ("added")
    fit();
}

int RankingView::selectedRow() const
{
    const QModelIndexList rows = selectionModel() ? selectionModel()->selectedRows()
                                                  : QModelIndexList{};
    return rows.isEmpty() ? -1 : rows.first().row();
}

void RankingView::selectRow(int row)
{
    if (row < 0) {
        clearSelection();
        return;
    }
    QTableView::selectRow(row);
    scrollTo(model()->index(row, 0));
}

void RankingView::keyPressEvent(QKeyEvent* event)
{
    const int row = selectedRow();
    if (row >= 0 && event->modifiers() == Qt::NoModifier &&
        (event->key() == Qt::Key_K || event->key() == Qt::Key_Delete ||
         event->key() == Qt::Key_Backspace)) {
        const QModelIndex cell = model()->index(row, RankingModel::KeyposeColumn);
        const bool on = cell.data(Qt::CheckStateRole).value<Qt::CheckState>() == Qt::Checked;
        const bool want = event->key() == Qt::Key_K ? !on : false;
        if (want != on)
            model()->setData(cell, want ? Qt::Checked : Qt::Unchecked, Qt::CheckStateRole);
        event->accept();
        return;
    }
    QTableView::keyPressEvent(event);
}

void RankingView::selectionChanged(const QItemSelection& selected,
                                   const QItemSelection& deselected)
{
    QTableView::selectionChanged(selected, deselected);
    emit rowSelected(selectedRow());
}

}  // namespace keypose::ui
