// The library window's library page: the filter bar, the folder tree, the tile grid, the table
// and the pose-search results in their stack, the counts and the status bar's tile size; the
// filters read from and written to their widgets, grid or table. docs/library_ui.md.
#include "ui/library/library_window.h"

#include "core/formats/reader_registry.h"
#include "core/kinematics/role_mapping_store.h"
#include "ui/dialogs/clip_health_dialog.h"
#include "ui/session/clip_session.h"

#include "ui/library/curating.h"
#include "ui/library/demo_banner.h"
#include "ui/library/folder_tree.h"
#include "ui/library/index_progress.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/notes_editor.h"
#include "ui/library/similar_view.h"
#include "ui/library/thumbnail_scheduler.h"
#include "ui/dialogs/help_menu.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_document.h"
#include "ui/session/clip_shell.h"
#include "ui/session/clip_view.h"
#include "ui/session/annotation_store.h"
#include "ui/session/playback_controller.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFileSystemWatcher>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QStackedWidget>
#include <QStatusBar>
#include <QTableView>
#include <QToolBar>
#include <QToolButton>
#include <QTreeView>
#include <QVBoxLayout>
#include <unordered_set>
#include <QtConcurrent/QtConcurrentRun>
#include <sys/stat.h>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace keypose::ui {

void LibraryWindow::buildLibraryPage()
{
    auto* page = new QWidget(m_pages);
    auto* layout = new QVBoxLayout(page);
    layout->setContentsMargins(4, 4, 4, 0);

    // Filter bar.
    auto* bar = new QHBoxLayout;
    m_text = new QLineEdit(page);
    m_text->setObjectName(QStringLiteral("libraryFilterText"));
    m_text->setPlaceholderText(tr("Filter by name, path or tag"));
    m_text->setToolTip(tr("Matches the path and the tags (Ctrl+F)"));
    m_text->setClearButtonEnabled(true);
    m_minDuration = new QDoubleSpinBox(page);
    m_maxDuration = new QDoubleSpinBox(page);
    for (QDoubleSpinBox* box : {m_minDuration, m_maxDuration}) {
        box->setRange(0, 100000);
        box->setDecimals(1);
        box->setSuffix(tr(" s"));
    }
    m_maxDuration->setSpecialValueText(tr("∞"));  // 0 shown as no limit
    m_minKeyposes = new QSpinBox(page);
    m_maxKeyposes = new QSpinBox(page);
    for (QSpinBox* box : {m_minKeyposes, m_maxKeyposes})
        box->setRange(0, 100000);
    m_maxKeyposes->setSpecialValueText(tr("∞"));
    m_format = new QComboBox(page);
    m_format->addItem(tr("All formats"), QString());
    for (const ClipReader& reader : clipReaders()) // the formats the scanner indexes
        m_format->addItem(QString::fromUtf8(reader.label), QString::fromUtf8(reader.name));
    m_editedOnly = new QCheckBox(tr("Edited"), page);
    m_problemsOnly = new QCheckBox(tr("Problems"), page);
    m_sortColumn = new QComboBox(page);
    for (int c = 0; c < LibraryModel::ColumnCount; ++c)
        m_sortColumn->addItem(tr("Sort: %1").arg(m_model->headerData(c, Qt::Horizontal,
                                                                      Qt::DisplayRole).toString()));
    m_sortOrder = new QToolButton(page);
    m_sortOrder->setCheckable(true);
    m_sortOrder->setText(QStringLiteral("↑"));
    m_sortOrder->setToolTip(tr("Ascending / descending"));
    m_counts = new QLabel(page);
    m_counts->setObjectName(QStringLiteral("libraryCounts"));
    // A width of its own (issue 15: with a stretch it gave up what the counter took as the
    // library grew); the stretch below takes what the bar has left.
    m_text->setFixedWidth(m_text->fontMetrics().averageCharWidth() * 34);
    bar->addWidget(m_text);
    bar->addWidget(new QLabel(tr("Duration"), page));
    bar->addWidget(m_minDuration);
    bar->addWidget(new QLabel(QStringLiteral("–"), page));
    bar->addWidget(m_maxDuration);
    bar->addWidget(new QLabel(tr("Keyposes"), page));
    bar->addWidget(m_minKeyposes);
    bar->addWidget(new QLabel(QStringLiteral("–"), page));
    bar->addWidget(m_maxKeyposes);
    bar->addWidget(m_format);
    bar->addWidget(m_editedOnly);
    bar->addWidget(m_problemsOnly);
    bar->addWidget(m_sortColumn);
    bar->addWidget(m_sortOrder);
    bar->addStretch(1);
    bar->addWidget(m_counts);
    layout->addLayout(bar);
    m_curationBar = new CurationFilterBar(page);
    layout->addWidget(m_curationBar);
    connect(m_curationBar, &CurationFilterBar::changed, this, &LibraryWindow::readFilterWidgets);
    connect(m_curationBar, &CurationFilterBar::clearRequested, this, &LibraryWindow::clearFilters);
    // Said when the filters leave nothing of a library that has clips (issue 15: "Problems"
    // with none showed a blank table). Shown by updateCounts().
    m_emptyNote = new QLabel(page);
    m_emptyNote->setObjectName(QStringLiteral("libraryEmptyNote"));
    m_emptyNote->setAlignment(Qt::AlignCenter);
    m_emptyNote->setContentsMargins(0, 12, 0, 12);
    m_emptyNote->hide();
    layout->addWidget(m_emptyNote);

    connect(m_text, &QLineEdit::textChanged, this, &LibraryWindow::readFilterWidgets);
    for (QDoubleSpinBox* box : {m_minDuration, m_maxDuration})
        connect(box, &QDoubleSpinBox::valueChanged, this, &LibraryWindow::readFilterWidgets);
    for (QSpinBox* box : {m_minKeyposes, m_maxKeyposes})
        connect(box, &QSpinBox::valueChanged, this, &LibraryWindow::readFilterWidgets);
    connect(m_format, &QComboBox::currentIndexChanged, this, &LibraryWindow::readFilterWidgets);
    connect(m_editedOnly, &QCheckBox::toggled, this, &LibraryWindow::readFilterWidgets);
    connect(m_problemsOnly, &QCheckBox::toggled, this, &LibraryWindow::readFilterWidgets);
    auto sort = [this] {
        const Qt::SortOrder order = m_sortOrder->isChecked() ? Qt::DescendingOrder
                                                             : Qt::AscendingOrder;
        m_sortOrder->setText(order == Qt::AscendingOrder ? QStringLiteral("↑") : QStringLiteral("↓"));
        m_table->horizontalHeader()->setSortIndicator(m_sortColumn->currentIndex(), order);
    };
    connect(m_sortColumn, &QComboBox::currentIndexChanged, this, sort);
    connect(m_sortOrder, &QToolButton::toggled, this, sort);

    // Folder tree | grid / table / similar poses.
    auto* split = new QSplitter(Qt::Horizontal, page);
    m_folders = new FolderTreeModel(m_model, tr("Library"), this);
    m_tree = new QTreeView(split);
    m_tree->setObjectName(QStringLiteral("libraryFolders"));
    m_tree->setModel(m_folders);
    m_tree->setHeaderHidden(true);
    m_tree->setMinimumWidth(160);
    connect(m_folders, &FolderTreeModel::rebuilt, m_tree, &QTreeView::expandAll);
    connect(m_tree, &QTreeView::clicked, this, [this] { readFilterWidgets(); });

    m_views = new QStackedWidget(split);
    m_grid = new LibraryGridView(m_views);
    m_grid->setModel(m_proxy);
    m_grid->setItemDelegate(new TileDelegate(m_grid, m_thumbnails.get(), m_grid));
    m_grid->setScheduler(m_thumbnails.get());
    m_grid->setThumbSize(m_thumbnails->displaySize().width());
    connect(m_grid, &LibraryGridView::thumbSizeChanged, this, [this](int thumb) {
        const qreal dpr = devicePixelRatioF();
        m_thumbnails->setSizes(ThumbnailScheduler::renderSizeFor(thumb, dpr), QSize(thumb, thumb));
        m_grid->scheduleThumbnails();
        QSettings().setValue(QLatin1String(kTileSizeKey), thumb);
        if (m_tileSlider)
            m_tileSlider->setValue(TileLayout::sizeIndex(thumb));
    });
    m_table = new QTableView(m_views);
    m_table->setObjectName(QStringLiteral("libraryTable"));
    m_table->setModel(m_proxy);
    m_table->setSelectionModel(m_grid->selectionModel());  // one selection, two views
    m_table->setSortingEnabled(true);
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->setSelectionMode(QAbstractItemView::ExtendedSelection); // Ctrl/Shift, Ctrl+A
    m_table->verticalHeader()->hide();
    m_table->verticalHeader()->setDefaultSectionSize(m_table->fontMetrics().height() + 6);
    // The path can be widened by hand, and elides in the middle, keeping the file name (issue
    // 15: stretched, it elided to "bvh-other/…" and could not be widened); the last column
    // takes the rest of the width.
    m_table->setTextElideMode(Qt::ElideMiddle);
    m_table->horizontalHeader()->setSectionResizeMode(LibraryModel::PathColumn,
                                                      QHeaderView::Interactive);
    m_table->horizontalHeader()->resizeSection(LibraryModel::PathColumn, 360);
    m_table->horizontalHeader()->setStretchLastSection(true);
    m_table->horizontalHeader()->setSortIndicator(LibraryModel::PathColumn, Qt::AscendingOrder);
    connect(m_table->horizontalHeader(), &QHeaderView::sortIndicatorChanged, this,
            [this](int column, Qt::SortOrder order) {
                const QSignalBlocker a(m_sortColumn), b(m_sortOrder);
                m_sortColumn->setCurrentIndex(column);
                m_sortOrder->setChecked(order == Qt::DescendingOrder);
                m_sortOrder->setText(order == Qt::AscendingOrder ? QStringLiteral("↑")
                                                                 : QStringLiteral("↓"));
            });
    connect(m_table, &QAbstractItemView::activated, this, [this](const QModelIndex& index) {
        openClip(m_proxy->idAt(index.row()));
    });
    connect(m_grid, &LibraryGridView::openRequested, this,
            [this](qint64 clip, int frame) { openClip(clip, frame); });
    connect(m_grid, &LibraryGridView::similarRequested, this, &LibraryWindow::findSimilar);

    auto* similarPage = new QWidget(m_views);
    auto* similarLayout = new QVBoxLayout(similarPage);
    similarLayout->setContentsMargins(0, 0, 0, 0);
    auto* similarBar = new QHBoxLayout;
    auto* similarBack = new QPushButton(tr("◀ Clips"), similarPage);
    m_similarTitle = new QLabel(similarPage);
    similarBar->addWidget(similarBack);
    similarBar->addWidget(m_similarTitle, 1);
    m_similarOptions = new SimilarOptionsBar(similarPage);
    similarBar->addWidget(m_similarOptions);
    connect(m_similarOptions, &SimilarOptionsBar::changed, this, &LibraryWindow::rerunSimilar);
    similarLayout->addLayout(similarBar);
    m_similar = new SimilarView(similarPage);
    m_similar->setScheduler(m_thumbnails.get());
    similarLayout->addWidget(m_similar, 1);
    connect(similarBack, &QPushButton::clicked, this,
            [this] { setGridMode(!m_tableAction || !m_tableAction->isChecked()); });
    connect(m_similar, &SimilarView::openRequested, this,
            [this](qint64 clip, int frame) { openClip(clip, frame); });

    m_views->addWidget(m_grid);
    m_views->addWidget(m_table);
    m_views->addWidget(similarPage);
    // The filters act on pose-search results too (issue 17: results only from clips that pass,
    // the search re-run on a change, rerunSimilar); only the sort is off there (results are by
    // distance). Issue 15 had them all off: they changed the count without filtering.
    connect(m_views, &QStackedWidget::currentChanged, this, [this](int view) {
        for (QWidget* sort : std::initializer_list<QWidget*> {m_sortColumn, m_sortOrder})
            sort->setEnabled(view != 2);
    });
    split->addWidget(m_tree);
    split->addWidget(m_views);
    split->setStretchFactor(1, 1);
    split->setSizes({200, 1000});
    layout->addWidget(split, 1);
    m_pages->addWidget(page);

    m_progress = new IndexProgressWidget(this);
    m_progress->hide();
    statusBar()->addPermanentWidget(m_progress, 1);
    // Tile size: the slider steps through the sizes as Ctrl+wheel and Ctrl+= / Ctrl+− do.
    m_tileSlider = new QSlider(Qt::Horizontal, this);
    m_tileSlider->setObjectName(QStringLiteral("tileSize"));
    m_tileSlider->setRange(0, TileLayout::kSizeCount - 1);
    m_tileSlider->setPageStep(1);
    m_tileSlider->setFixedWidth(110);
    m_tileSlider->setFocusPolicy(Qt::NoFocus);
    m_tileSlider->setToolTip(tr("Tile size (Ctrl+wheel, Ctrl+= / Ctrl+−)"));
    m_tileSlider->setValue(TileLayout::sizeIndex(m_grid->thumbSize()));
    connect(m_tileSlider, &QSlider::valueChanged, this,
            [this](int i) { m_grid->setThumbSize(TileLayout::kThumbSizes[i]); });
    statusBar()->addPermanentWidget(m_tileSlider);
    connect(m_progress, &IndexProgressWidget::cancelRequested, this, &LibraryWindow::cancelIndexing);
    connect(m_proxy, &QAbstractItemModel::modelReset, this, &LibraryWindow::updateCounts);
    connect(m_proxy, &QAbstractItemModel::layoutChanged, this, &LibraryWindow::updateCounts);
    connect(m_proxy, &QAbstractItemModel::rowsInserted, this, &LibraryWindow::updateCounts);
    connect(m_proxy, &QAbstractItemModel::rowsRemoved, this, &LibraryWindow::updateCounts);
}

// ---- filters ----

void LibraryWindow::readFilterWidgets()
{
    LibraryFilter f;
    f.text = m_text->text().trimmed();
    f.minDuration = m_minDuration->value();
    if (m_maxDuration->value() > 0)
        f.maxDuration = m_maxDuration->value();
    f.minKeyposes = m_minKeyposes->value();
    if (m_maxKeyposes->value() > 0)
        f.maxKeyposes = m_maxKeyposes->value();
    f.format = m_format->currentData().toString();
    f.editedOnly = m_editedOnly->isChecked();
    f.problemsOnly = m_problemsOnly->isChecked();
    const QModelIndex folder = m_tree->currentIndex();
    f.folder = folder.isValid() ? folder.data(FolderTreeModel::FolderRole).toString() : QString();
    m_curationBar->readInto(f);
    m_proxy->setFilter(f);
    updateCounts();
    m_grid->scheduleThumbnails();
    rerunSimilar(); // when the results page is shown
}

void LibraryWindow::setFilter(const LibraryFilter& f)
{
    {
        const QSignalBlocker b1(m_text), b2(m_minDuration), b3(m_maxDuration), b4(m_minKeyposes),
            b5(m_maxKeyposes), b6(m_format), b7(m_editedOnly), b8(m_problemsOnly);
        m_text->setText(f.text);
        m_minDuration->setValue(f.minDuration);
        m_maxDuration->setValue(std::isfinite(f.maxDuration) ? f.maxDuration : 0);
        m_minKeyposes->setValue(f.minKeyposes);
        m_maxKeyposes->setValue(f.maxKeyposes == std::numeric_limits<int>::max() ? 0
                                                                                  : f.maxKeyposes);
        m_format->setCurrentIndex(std::max(0, m_format->findData(f.format)));
        m_editedOnly->setChecked(f.editedOnly);
        m_problemsOnly->setChecked(f.problemsOnly);
        const QModelIndex folder = m_folders->indexOfFolder(f.folder);
        m_tree->setCurrentIndex(f.folder.isEmpty() ? QModelIndex() : folder);
        m_curationBar->showFilter(f);
    }
    readFilterWidgets();
}

void LibraryWindow::updateCounts()
{
    const QLocale locale;
    int problems = 0;
    std::map<QString, QString> tags; // by lower case: each tag once, sorted (as Library::allTags)
    for (const library::ClipRow& c : m_model->clips()) {
        problems += !c.problem.empty() || c.missing;
        for (const std::string& t : c.tags)
            tags.emplace(QString::fromStdString(t).toLower(), QString::fromStdString(t));
    }
    QStringList offered;
    for (const auto& [key, tag] : tags)
        offered << tag;
    m_curationBar->setTags(offered);
    QString text = tr("%1 clips · %2 shown").arg(locale.toString(m_model->rowCount()),
                                                 locale.toString(m_proxy->rowCount()));
    if (problems > 0)
        text += problems == 1 ? tr(" · 1 problem") : tr(" · %1 problems").arg(problems);
    // The grid selects column 0 only, the table whole rows: count column 0.
    int selected = 0;
    for (const QModelIndex& index : m_grid->selectionModel()->selectedIndexes())
        selected += index.column() == 0;
    if (selected > 0)
        text += tr(" · %1 selected").arg(locale.toString(selected));
    m_counts->setText(text);
    const bool none = m_proxy->rowCount() == 0 && m_model->rowCount() > 0;
    m_emptyNote->setText(!none ? QString()
            : m_proxy->filter().problemsOnly && problems == 0
            ? tr("No clip in this library has a problem: every file was read and analysed.")
            : tr("No clip matches the filters."));
    m_emptyNote->setVisible(none);
}

void LibraryWindow::clearFilters()
{
    setFilter(LibraryFilter {});
}

void LibraryWindow::setGridMode(bool grid)
{
    m_views->setCurrentIndex(grid ? 0 : 1);
    m_gridAction->setChecked(grid);
    m_tableAction->setChecked(!grid);
    if (grid)
        m_grid->scheduleThumbnails();
}

bool LibraryWindow::isGridMode() const { return m_views->currentIndex() == 0; }

}  // namespace keypose::ui
