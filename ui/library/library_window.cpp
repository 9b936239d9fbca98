#include "ui/library/library_window.h"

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
#include "ui/library/library_edits_backend.h"
#include "ui/library/library_truth_backend.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_document.h"
#include "ui/session/clip_shell.h"
#include "ui/session/clip_view.h"
#include "ui/session/edits_store.h"
#include "ui/session/truth_store.h"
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

namespace {

constexpr int kMaxRecent = 10;
const char* const kRecentKey = "library/recent";
const char* const kTileSizeKey = "library/tileSize";  // the thumbnail size, logical pixels

QString dirOfUrls(const QMimeData* mime)
{
    if (!mime || !mime->hasUrls())
        return {};
    for (const QUrl& url : mime->urls())
        if (url.isLocalFile() && QFileInfo(url.toLocalFile()).isDir())
            return url.toLocalFile();
    return {};
}

}  // namespace

// The thumbnail worker's own Library connection, opened by the worker on its first thumbnail
// (not on the way to the first screen), replaced when another library is opened.
struct LibraryWindow::SharedLibrary {
    std::shared_ptr<library::Library> get()
    {
        std::lock_guard lock(mutex);
        if (!lib && !failed && !root.empty()) {
            try {
                lib = std::shared_ptr<library::Library>(library::Library::open(root, dbDir));
            } catch (const std::exception&) {
                failed = true;  // the UI's own connection reports what is wrong
            }
        }
        return lib;
    }
    void set(const std::string& r, const std::string& d)
    {
        std::lock_guard lock(mutex);
        lib.reset();
        failed = false;
        root = r;
        dbDir = d;
    }
    std::mutex mutex;
    std::string root, dbDir;
    bool failed = false;
    std::shared_ptr<library::Library> lib;
};

// What the opening job hands to the UI thread.
struct LibraryWindow::Opened {
    QString root;
    std::shared_ptr<library::Library> lib;
    QString dbDir;
    std::vector<library::ClipRow> clips;
    QString error;
};

LibraryWindow::LibraryWindow(QWidget* parent)
    : QMainWindow(parent)
    , m_thumbLib(std::make_shared<SharedLibrary>())
    , m_model(new LibraryModel(this))
    , m_proxy(new LibraryFilterModel(this))
{
    setObjectName(QStringLiteral("libraryWindow"));
    setWindowTitle(tr("Keypose Library"));
    setAcceptDrops(true);
    m_proxy->setSourceModel(m_model);
    m_proxy->sort(LibraryModel::PathColumn, Qt::AscendingOrder);

    // The thumbnail worker reads and writes the cache database through its own Library
    // connection, and reads clips from the root; both are set once a library is open.
    ThumbnailScheduler::Source source;
    auto holder = m_thumbLib;
    source.clipPath = [holder](std::int64_t id) -> QString {
        std::shared_ptr<library::Library> lib = holder->get();
        if (!lib)
            return {};
        const std::optional<library::ClipRow> row = lib->clip(id);
        return row ? QString::fromStdString(lib->absolutePath(*row)) : QString();
    };
    source.load = [holder](std::int64_t id, int frame, int size) -> std::optional<QByteArray> {
        std::shared_ptr<library::Library> lib = holder->get();
        if (!lib)
            return std::nullopt;
        const auto png = lib->thumbnail(id, frame, size);
        if (!png)
            return std::nullopt;
        return QByteArray(reinterpret_cast<const char*>(png->data()), qsizetype(png->size()));
    };
    source.store = [holder](std::int64_t id, int frame, int size, const QByteArray& png) {
        std::shared_ptr<library::Library> lib = holder->get();
        if (lib)
            lib->storeThumbnail(id, frame, size,
                                std::vector<unsigned char>(png.begin(), png.end()));
    };
    const qreal dpr = qApp->primaryScreen() ? qApp->primaryScreen()->devicePixelRatio() : 1.0;
    const int thumb = TileLayout::kThumbSizes[TileLayout::sizeIndex(
        QSettings().value(QLatin1String(kTileSizeKey), TileLayout::kDefaultThumb).toInt())];
    m_thumbnails = std::make_unique<ThumbnailScheduler>(
        std::move(source), ThumbnailScheduler::renderSizeFor(thumb, dpr), QSize(thumb, thumb),
        dpr);

    m_pages = new QStackedWidget(this);
    setCentralWidget(m_pages);
    buildLibraryPage();
    buildClipPage();
    buildMenus();
    buildCurating();
    buildBatch();
    buildNotes();
    addHelpMenu(this);  // last in the menu bar; the clip window's Help (issue 17)
    attachDemoBanner(this);  // shown while the demo library is open (issue 21)

    m_drainTimer.setInterval(100);
    connect(&m_drainTimer, &QTimer::timeout, this, &LibraryWindow::drainIndexing);
    connect(&m_indexing, &QFutureWatcher<Indexed>::finished, this,
            &LibraryWindow::onIndexingFinished);
    connect(&m_opening, &QFutureWatcher<std::shared_ptr<Opened>>::finished, this,
            [this] { applyOpened(m_opening.result()); });
    m_watchTimer.setSingleShot(true);
    m_watchTimer.setInterval(1500);
    connect(&m_watchTimer, &QTimer::timeout, this, &LibraryWindow::rescan);
    // Outside changes: a cheap stamp read each second (one indexed SELECT), more only when it
    // moved.
    m_outsideTimer.setInterval(1000);
    connect(&m_outsideTimer, &QTimer::timeout, this, &LibraryWindow::checkOutsideChanges);
    connect(&m_outsideRows, &QFutureWatcher<std::vector<library::ClipRow>>::finished, this,
            [this] {
                const std::vector<library::ClipRow> rows = m_outsideRows.result();
                for (const library::ClipRow& row : rows) {
                    const library::ClipRow* shown = m_model->clipById(row.id);
                    if (!shown)
                        continue; // new clips come with the indexer's rows
                    if (row.id == m_currentClip && m_clipLoaded && showsCurrentClip()) {
                        // The open clip's tile follows its document (merged already).
                        const KeyposeDocument* doc = m_clipDoc->document();
                        m_model->setKeyposes(row.id, doc->keyposes(), !doc->edits().empty());
                        continue;
                    }
                    if (shown->keyposes != row.keyposes || shown->edited != row.edited
                        || shown->note != row.note || shown->missing != row.missing
                        || shown->rating != row.rating || shown->label != row.label
                        || shown->tags != row.tags || shown->hasTruth != row.hasTruth)
                        m_model->upsertClip(row);
                }
                updateCounts();
                emit tilesRefreshed();
            });
    resize(1280, 860);
}

LibraryWindow::~LibraryWindow()
{
    m_cancel = true;
    m_outsideTimer.stop();
    m_outsideRows.waitForFinished();
    m_opening.waitForFinished();
    m_indexing.waitForFinished();
    m_searchWarmup.waitForFinished();
    m_thumbnails.reset();  // stops the worker before the libraries go
    delete m_batch; // stops a batch after its current clip, before the widgets it reports to go
    m_batch = nullptr;
    // The shell and the view borrow the clip document: they go first.
    delete m_clipShell;
    delete m_clipView;
    delete m_clipDoc;
}

void LibraryWindow::setInteractive(bool on)
{
    m_interactive = on;
    m_clipDoc->setInteractive(on);
    m_clipShell->setInteractive(on);
    if (m_notes)
        m_notes->setInteractive(on);
}

// ---- building ----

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
    m_format->addItem(QStringLiteral("BVH"), QStringLiteral("bvh"));
    m_format->addItem(QStringLiteral("ASF/AMC"), QStringLiteral("asf-amc"));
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

void LibraryWindow::buildClipPage()
{
    auto* page = new QWidget(m_pages);
    auto* layout = new QVBoxLayout(page);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(0);
    auto* bar = new QToolBar(page);
    bar->setObjectName(QStringLiteral("clipNavigation"));
    m_backAction = bar->addAction(tr("◀ Back to Library"), this, &LibraryWindow::showLibrary);
    m_backAction->setObjectName(QStringLiteral("actionBackToLibrary"));
    m_backAction->setShortcuts({QKeySequence(Qt::Key_Escape), QKeySequence(Qt::ALT | Qt::Key_Up)});
    m_previousAction = bar->addAction(tr("Previous Clip"), this, &LibraryWindow::previousClip);
    m_previousAction->setObjectName(QStringLiteral("actionPreviousClip"));
    m_previousAction->setShortcuts({QKeySequence(Qt::ALT | Qt::Key_Left),
                                    QKeySequence(Qt::ALT | Qt::Key_PageUp)});
    m_nextAction = bar->addAction(tr("Next Clip"), this, &LibraryWindow::nextClip);
    m_nextAction->setObjectName(QStringLiteral("actionNextClip"));
    m_nextAction->setShortcuts({QKeySequence(Qt::ALT | Qt::Key_Right),
                                QKeySequence(Qt::ALT | Qt::Key_PageDown)});
    m_similarAction = bar->addAction(tr("Find Similar Poses"), this, [this] {
        // The keypose at or before the current frame (pose search covers keyposes).
        const std::vector<int>& keys = m_clipDoc->document()->keyposes();
        const int at = m_clipDoc->playback()->frame();
        int frame = keys.empty() ? -1 : keys.front();
        for (int k : keys)
            if (k <= at)
                frame = k;
        if (frame >= 0)
            findSimilar(m_currentClip, frame, false);
    });
    m_similarAction->setObjectName(QStringLiteral("actionFindSimilarPoses"));
    for (QAction* a : {m_backAction, m_previousAction, m_nextAction, m_similarAction})
        a->setShortcutContext(Qt::WidgetWithChildrenShortcut);
    page->addActions({m_backAction, m_previousAction, m_nextAction});
    m_clipTitle = new QLabel(bar);
    layout->addWidget(bar);

    // The clip document and its view; its edits go to the library database through the edits
    // backend set when a library opens (EditsStore saves from a queued slot, never inside an
    // undo command).
    m_clipDoc = new ClipDocument(this);
    m_clipView = new ClipView(m_clipDoc, page);
    // A keypose's menu in the strip and the ranking: pose search over the whole library.
    m_clipView->setFrameMenuExtender([this](QMenu& menu, int frame) {
        QAction* similar = menu.addAction(tr("Find Similar Poses to Frame %1").arg(frame), this,
                                          [this, frame] { findSimilar(m_currentClip, frame, false); });
        similar->setObjectName(QStringLiteral("actionFindSimilarToFrame"));
        QAction* mirrored = menu.addAction(tr("Find Similar Poses, Mirrored Too"), this,
                                           [this, frame] { findSimilar(m_currentClip, frame, true); });
        mirrored->setObjectName(QStringLiteral("actionFindSimilarMirroredToFrame"));
    });
    layout->addWidget(m_clipView, 1);
    // The clip window's chrome (issue 15): the same toolbar controls, status indicators and
    // dialogs as the standalone window, over the view's one set of actions.
    m_clipShell = new ClipShell(this, m_clipDoc, m_clipView);
    bar->addSeparator();
    ClipActions* actions = m_clipView->clipActions();
    bar->addActions({actions->undo, actions->redo, actions->toggle, actions->info});
    // Clip ▸ Info: the clip-health dialog; a mapping chosen there is stored for the library's
    // skeleton and the clip re-analysed (after the dialog has closed).
    m_clipShell->setRoleMappingHandler([this](const RoleMapping& mapping) {
        const KeyposeDocument* d = m_clipDoc->document();
        if (!d->clip() || !m_lib)
            return;
        try {
            m_lib->roleMappings()->remember(skeletonSignature(d->clip()->skeleton), mapping);
        } catch (const std::exception& e) {
            showMessage(tr("Role mapping not saved"), QString::fromUtf8(e.what()));
            return;
        }
        m_clipDoc->session()->reanalyse();
        statusBar()->showMessage(
            tr("Mapping stored for this skeleton; Rescan (F5) re-analyses the library"), 10000);
    });
    // Edit ▸ Parameters: the clip's parameters in this library (its overrides over the
    // library's), stored as overrides; the open clip is re-analysed with them.
    connect(actions->settings, &QAction::triggered, this, &LibraryWindow::editClipParams);
    bar->addSeparator();
    m_clipShell->fillToolBar(bar);
    bar->addWidget(m_clipTitle);
    connect(m_clipDoc, &ClipDocument::clipReady, this, &LibraryWindow::onClipReady);
    connect(m_clipDoc->document(), &KeyposeDocument::editsChanged, this,
            &LibraryWindow::onEditsChanged);
    connect(m_clipDoc->store(), &EditsStore::saved, this, &LibraryWindow::onEditsSaved);
    connect(m_clipDoc->store(), &EditsStore::saveFailed, this, [this](const QString& error) {
        statusBar()->showMessage(tr("Edits NOT stored: %1").arg(error));
    });
    connect(m_clipShell, &ClipShell::titleChanged, this, &LibraryWindow::updateTitle);
    connect(m_clipDoc, &ClipDocument::statusMessage, this,
            [this](const QString& text, int ms) { statusBar()->showMessage(text, ms); });
    connect(m_clipDoc, &ClipDocument::notice, this,
            [this](const QString& title, const QString& text, bool error) {
                if (error)
                    showMessage(title, text);
                else
                    statusBar()->showMessage(text, 10000);
            });
    connect(m_clipDoc, &ClipDocument::loadFailed, this, [this](const QString& message) {
        statusBar()->showMessage(message, 15000);
    });
    m_pages->addWidget(page);
}

void LibraryWindow::buildMenus()
{
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* open = file->addAction(tr("Open &Folder…"), this, &LibraryWindow::showOpenFolderDialog);
    open->setObjectName(QStringLiteral("actionOpenFolder"));
    open->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O));
    m_recentMenu = file->addMenu(tr("Recent &Libraries"));
    updateRecentMenu();
    file->addAction(tr("Open &Demo Library"), this, [this] {
        QString error;
        const QString dir = prepareDemoLibrary(&error);
        if (dir.isEmpty())
            showMessage(tr("Cannot open the demo library"), error);
        else
            openLibrary(dir);
    })->setObjectName(QStringLiteral("actionOpenDemoLibrary"));
    m_rescanAction = file->addAction(tr("&Rescan"), this, &LibraryWindow::rescan);
    m_rescanAction->setObjectName(QStringLiteral("actionRescan"));
    m_rescanAction->setShortcut(QKeySequence(Qt::Key_F5));
    m_rescanAction->setShortcutContext(Qt::WidgetWithChildrenShortcut);
    m_pages->widget(0)->addAction(m_rescanAction);  // F5 in the clip view re-analyses the clip
    // The clip window's File entries (Save, Save As, Export Keyposes, Export ▸ BVH): on the
    // clip page only.
    QAction* clipFilePart = file->addSeparator();
    const QList<QAction*> fileBefore = file->actions();
    m_clipShell->fillFileMenu(file);
    QList<QAction*> clipFile{clipFilePart};
    for (QAction* x : file->actions())
        if (!fileBefore.contains(x))
            clipFile << x;
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, qApp, &QApplication::closeAllWindows);

    QMenu* view = menuBar()->addMenu(tr("&View"));
    m_gridAction = view->addAction(tr("&Grid"), this, [this] { setGridMode(true); });
    m_gridAction->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_1));
    m_tableAction = view->addAction(tr("&Table"), this, [this] { setGridMode(false); });
    m_tableAction->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_2));
    m_gridAction->setObjectName(QStringLiteral("actionGrid"));
    m_tableAction->setObjectName(QStringLiteral("actionTable"));
    for (QAction* a : {m_gridAction, m_tableAction}) {
        a->setCheckable(true);
        m_pages->widget(0)->addAction(a);
        a->setShortcutContext(Qt::WidgetWithChildrenShortcut);
    }
    m_gridAction->setChecked(true);
    view->addSeparator();
    QAction* larger = view->addAction(tr("&Larger Tiles"), this, [this] { m_grid->zoomBy(1); });
    larger->setShortcuts({QKeySequence(Qt::CTRL | Qt::Key_Equal),
                          QKeySequence(Qt::CTRL | Qt::Key_Plus)});
    QAction* smaller = view->addAction(tr("&Smaller Tiles"), this, [this] { m_grid->zoomBy(-1); });
    smaller->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Minus));
    QAction* reset = view->addAction(tr("&Default Tile Size"), this,
                                     [this] { m_grid->setThumbSize(TileLayout::kDefaultThumb); });
    reset->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
    larger->setObjectName(QStringLiteral("actionLargerTiles"));
    smaller->setObjectName(QStringLiteral("actionSmallerTiles"));
    reset->setObjectName(QStringLiteral("actionDefaultTileSize"));
    // Library page only: in the clip view these keys belong to the clip's own views.
    for (QAction* a : {larger, smaller, reset}) {
        m_pages->widget(0)->addAction(a);
        a->setShortcutContext(Qt::WidgetWithChildrenShortcut);
    }
    buildHoverMenu(view);

    QMenu* clip = menuBar()->addMenu(tr("&Clip"));
    clip->addActions({m_backAction, m_previousAction, m_nextAction, m_similarAction});

    // The clip page has the clip window's Edit, View and Playback menus and its Clip entries
    // (issue 15), from the clip view's one set of actions; on the library page they are hidden
    // and the library's View shows. Edit ▸ Parameters edits the clip's overrides in this library
    // (editClipParams).
    ClipActions* a = m_clipView->clipActions();
    const ClipActions::Menus clipMenus = a->makeMenus(this, m_clipView->filteredCurvesMenu());
    menuBar()->insertMenu(view->menuAction(), clipMenus.edit);
    menuBar()->insertMenu(clip->menuAction(), clipMenus.view);
    menuBar()->addMenu(clipMenus.playback);
    QAction* clipPart = clip->addSeparator();
    clip->addActions({a->info, a->notes, a->reanalyse});
    clip->setToolTipsVisible(true);
    clipMenus.edit->setObjectName(QStringLiteral("menuClipEdit"));
    clipMenus.view->setObjectName(QStringLiteral("menuClipView"));
    clipMenus.playback->setObjectName(QStringLiteral("menuClipPlayback"));
    view->setObjectName(QStringLiteral("menuLibraryView"));
    // Back to Library only where there is a way back: from the clip page (issue 15).
    auto pageShown = [this, view, clipMenus, clipPart, a, clipFile](int page) {
        m_backAction->setEnabled(page == 1);
        for (QAction* x : clipFile)
            x->setVisible(page == 1);
        m_clipShell->setIndicatorsShown(page == 1);
        updateTitle();
        m_tileSlider->setVisible(page == 0);
        view->menuAction()->setVisible(page == 0);
        for (QMenu* m : {clipMenus.edit, clipMenus.view, clipMenus.playback})
            m->menuAction()->setVisible(page == 1);
        clipPart->setVisible(page == 1);
        a->info->setVisible(page == 1);
        a->notes->setVisible(page == 1);
        a->reanalyse->setVisible(page == 1);
        a->settings->setVisible(page == 1);
    };
    connect(m_pages, &QStackedWidget::currentChanged, this, pageShown);
    pageShown(m_pages->currentIndex());
}

// ---- opening ----

void LibraryWindow::openLibrary(const QString& dir, const QString& dbDir)
{
    cancelIndexing();
    m_indexing.waitForFinished();
    m_opening.waitForFinished();
    const QString root = QFileInfo(dir).absoluteFilePath();
    statusBar()->showMessage(tr("Opening %1…").arg(QDir::toNativeSeparators(root)));
    m_opening.setFuture(QtConcurrent::run([root, dbDir] {
        auto o = std::make_shared<Opened>();
        o->root = root;
        o->dbDir = dbDir;
        try {
            o->lib = std::shared_ptr<library::Library>(
                library::Library::open(root.toStdString(), dbDir.toStdString()));
            o->clips = o->lib->clips();
        } catch (const std::exception& e) {
            o->error = QString::fromUtf8(e.what());
        }
        return o;
    }));
}

void LibraryWindow::applyOpened(const std::shared_ptr<Opened>& o)
{
    if (!o->error.isEmpty()) {
        statusBar()->showMessage(tr("Could not open the library: %1").arg(o->error));
        showMessage(tr("Cannot open the library"), o->error);
        emit openFailed(o->error);
        return;
    }
    showLibrary();
    m_root = o->root;
    m_lib = o->lib;
    m_thumbLib->set(o->root.toStdString(), o->dbDir.toStdString());
    m_clipDoc->store()->setBackend(std::make_unique<LibraryEditsBackend>(m_lib, m_root));
    m_clipDoc->truthStore()->setBackend(std::make_unique<LibraryTruthBackend>(m_lib, m_root));
    // Role mappings are library-wide: the clip view and the indexer read the same store.
    m_clipDoc->session()->setMappingStore(m_lib->roleMappings());
    m_currentClip = -1;
    m_model->setClips(std::move(o->clips));
    updateTitle();
    addRecent(m_root);
    statusBar()->showMessage(m_lib->location().fallback
                                 ? tr("The folder is read-only: the index is kept in %1")
                                       .arg(QString::fromStdString(m_lib->location().dbDir))
                                 : QString(), 8000);
    updateCounts();
    watchFolders();
    try {
        m_userStamp = m_lib->userDataStamp();
    } catch (const std::exception&) {
        m_userStamp = 0;
    }
    m_outsideTimer.start();
    emit libraryOpened();
    // Pose search's data (every descriptor, ~120 ms for 2,500 clips) loaded off the UI thread
    // now, so that the first "Find Similar Poses" answers as fast as the next ones.
    m_searchWarmup = QtConcurrent::run([lib = m_lib] {
        try {
            lib->prepareSearch();
        } catch (const std::exception&) { // a damaged cache: the search itself will say so
        }
    });
    if (m_autoIndex)
        startIndexing();
}

LibraryWindow* LibraryWindow::openInNewWindow(const QString& dir, const QString& dbDir)
{
    auto* w = new LibraryWindow;
    w->setAttribute(Qt::WA_DeleteOnClose);
    w->openLibrary(dir, dbDir);
    w->show();
    return w;
}

QStringList LibraryWindow::recentLibraries()
{
    return QSettings().value(QLatin1String(kRecentKey)).toStringList();
}

void LibraryWindow::showOpenFolderDialog()
{
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Open Folder as Library"),
                                                          m_root);
    if (!dir.isEmpty())
        openLibrary(dir);
}

void LibraryWindow::addRecent(const QString& dir)
{
    QSettings settings;
    QStringList recent = settings.value(QLatin1String(kRecentKey)).toStringList();
    recent.removeAll(dir);
    recent.prepend(dir);
    while (recent.size() > kMaxRecent)
        recent.removeLast();
    settings.setValue(QLatin1String(kRecentKey), recent);
    updateRecentMenu();
}

void LibraryWindow::updateRecentMenu()
{
    m_recentMenu->clear();
    const QStringList recent = recentLibraries();
    for (const QString& dir : recent)
        m_recentMenu->addAction(QDir::toNativeSeparators(dir), this,
                                [this, dir] { openLibrary(dir); });
    m_recentMenu->setEnabled(!recent.isEmpty());
}

// ---- indexing ----

void LibraryWindow::startIndexing()
{
    if (!m_lib)
        return;
    if (m_indexing.isRunning()) {
        m_rescanPending = true;
        return;
    }
    m_cancel = false;
    m_progress->setProgress({});
    m_progress->show();
    std::shared_ptr<library::Library> lib = m_lib;
    library::IndexOptions options;
    options.cancel = &m_cancel;
    options.progress = [this](const library::IndexProgress& p) {
        std::lock_guard lock(m_sharedMutex);
        m_sharedProgress = p;
    };
    options.clipDone = [this](const library::ClipRow& row) {
        std::lock_guard lock(m_sharedMutex);
        m_sharedRows.push_back(row);
    };
    m_indexing.setFuture(QtConcurrent::run([lib, options] {
        Indexed r;
        try {
            r.summary = lib->index(options);
            r.clips = lib->clips();
        } catch (const std::exception& e) {
            r.error = QString::fromUtf8(e.what());
        }
        return r;
    }));
    m_drainTimer.start();
}

void LibraryWindow::drainIndexing()
{
    library::IndexProgress progress;
    std::vector<library::ClipRow> rows;
    {
        std::lock_guard lock(m_sharedMutex);
        progress = m_sharedProgress;
        rows.swap(m_sharedRows);
    }
    m_progress->setProgress(progress);
    for (const library::ClipRow& row : rows) {
        m_thumbnails->forget(row.id);  // re-analysed: its keyposes (and pictures) may differ
        m_model->upsertClip(row);
    }
    if (!rows.empty())
        updateCounts();
}

void LibraryWindow::onIndexingFinished()
{
    m_drainTimer.stop();
    drainIndexing();
    m_progress->hide();
    Indexed result = m_indexing.result();
    const library::IndexSummary& summary = result.summary;
    if (!result.error.isEmpty()) {
        statusBar()->showMessage(tr("Indexing failed: %1").arg(result.error));
    } else if (m_lib) {
        // The index knows what was removed, moved or went missing: bring every row up to date
        // without a reset (the grid keeps its place).
        const std::vector<library::ClipRow>& clips = result.clips;
        std::set<std::int64_t> ids;
        for (const library::ClipRow& c : clips) {
            ids.insert(c.id);
            const library::ClipRow* shown = m_model->clipById(c.id);
            if (!shown || shown->relPath != c.relPath || shown->missing != c.missing
                || shown->keyposes != c.keyposes || shown->problem != c.problem
                || shown->analysed != c.analysed || shown->edited != c.edited
                || shown->rating != c.rating || shown->label != c.label || shown->tags != c.tags)
                m_model->upsertClip(c);
        }
        std::vector<std::int64_t> gone;
        for (const library::ClipRow& c : m_model->clips())
            if (!ids.count(c.id))
                gone.push_back(c.id);
        for (std::int64_t id : gone)
            m_model->removeClip(id);
        watchFolders();
    }
    if (result.error.isEmpty())
        statusBar()->showMessage(
            summary.cancelled
                ? tr("Indexing cancelled; it resumes on the next rescan")
                : tr("Indexed: %1 new, %2 changed, %3 unchanged, %4 moved, %5 missing, %6 failed")
                      .arg(summary.added).arg(summary.changed).arg(summary.unchanged)
                      .arg(summary.moved).arg(summary.missing).arg(summary.failed),
            15000);
    updateCounts();
    emit indexingFinished(summary);
    if (m_rescanPending) {
        m_rescanPending = false;
        startIndexing();
    }
}

void LibraryWindow::rescan() { startIndexing(); }

void LibraryWindow::cancelIndexing()
{
    m_cancel = true;
    m_rescanPending = false;
}

void LibraryWindow::watchFolders()
{
    // New, changed and removed files show up as changes of their folder; a change starts a
    // rescan once the folder has been quiet for a moment.
    if (!m_watcher) {
        m_watcher = new QFileSystemWatcher(this);
        connect(m_watcher, &QFileSystemWatcher::directoryChanged, this,
                [this] { m_watchTimer.start(); });
    }
    if (!m_watcher->directories().isEmpty())
        m_watcher->removePaths(m_watcher->directories());
    QStringList dirs {m_root};
    std::set<QString> seen;
    for (const library::ClipRow& c : m_model->clips()) {
        QString folder = LibraryModel::folderOf(c);
        if (!folder.isEmpty() && seen.insert(folder).second)
            dirs << QDir(m_root).filePath(folder);
    }
    m_watcher->addPaths(dirs);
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

// ---- curating (issue 17) ----

// The Curate menu: its actions' keys (0–5 rating, Alt+0–5 label, Ctrl+T tags) act on the grid or
// the table only, so that typing in the filter text stays typing. Ctrl+F focuses that text.
void LibraryWindow::buildCurating()
{
    QMenu* curate = menuBar()->addMenu(tr("C&urate"));
    curate->setObjectName(QStringLiteral("menuCurate"));
    CurationActions actions;
    actions.rate = [this](int n) { rateClips(n); };
    actions.label = [this](library::ColourLabel l) { toggleLabel(l); };
    actions.editTags = [this] { editTags(); };
    addCurationMenus(*curate, nullptr, actions);
    std::vector<QAction*> all;
    for (QAction* a : curate->actions()) {
        if (a->menu())
            for (QAction* sub : a->menu()->actions())
                all.push_back(sub);
        else
            all.push_back(a);
    }
    for (QAction* a : all) {
        a->setCheckable(false); // acts on the selection; the tile and table show the state
        a->setShortcutContext(Qt::WidgetWithChildrenShortcut);
        m_views->addAction(a);
    }
    curate->addSeparator();
    QAction* find = curate->addAction(tr("&Find in Library"), this, [this] {
        m_text->setFocus(Qt::ShortcutFocusReason);
        m_text->selectAll();
    });
    find->setObjectName(QStringLiteral("actionFindInLibrary"));
    find->setShortcut(QKeySequence::Find);
    find->setShortcutContext(Qt::WidgetWithChildrenShortcut);
    m_pages->widget(0)->addAction(find);
    QAction* clear = curate->addAction(tr("&Clear Filters"), this, &LibraryWindow::clearFilters);
    clear->setObjectName(QStringLiteral("actionClearFilters"));

    // The tile's context menu and the table's: Rating ▸, Label ▸, Tags… for the clicked clip,
    // or for the selection when it holds the clicked clip.
    auto extend = [this](QMenu& menu, qint64 clip) {
        std::vector<qint64> clips = selectedClips();
        if (std::find(clips.begin(), clips.end(), clip) == clips.end())
            clips = {clip};
        CurationActions a;
        a.rate = [this, clips](int n) { rateClips(n, clips); };
        a.label = [this, clips](library::ColourLabel l) { toggleLabel(l, clips); };
        a.editTags = [this, clips] { editTags(clips); };
        addCurationMenus(menu, m_model->clipById(clip), a);
        // The batch actions, when the clicked clip is one of the selection (issue 17).
        if (m_grid->selectionModel()->isSelected(m_proxy->indexOfId(clip))) {
            menu.addSeparator();
            BatchActions b;
            b.run = [this, clips](BatchKind k) { chooseBatchFolder(k, clips); };
            b.copyPaths = [this, clips] { copyClipPaths(clips); };
            b.reveal = [this, clips] { revealClips(clips); };
            addBatchMenu(menu, int(clips.size()), b);
        }
    };
    m_grid->setMenuExtender(extend);
    m_table->setContextMenuPolicy(Qt::CustomContextMenu);
    connect(m_table, &QWidget::customContextMenuRequested, this, [this, extend](const QPoint& at) {
        const qint64 clip = m_proxy->idAt(m_table->indexAt(at).row());
        if (clip < 0)
            return;
        QMenu menu(this);
        extend(menu, clip);
        menu.exec(m_table->viewport()->mapToGlobal(at));
    });
}

std::vector<qint64> LibraryWindow::selectedClips() const
{
    std::vector<qint64> out;
    const QItemSelectionModel* selection = m_grid->selectionModel();
    std::vector<int> rows; // in the shown order, whatever order they were picked in
    for (const QModelIndex& index : selection->selectedIndexes())
        if (index.column() == 0)
            rows.push_back(index.row());
    std::sort(rows.begin(), rows.end());
    for (int row : rows)
        out.push_back(m_proxy->idAt(row));
    const QModelIndex current = selection->currentIndex();
    if (out.empty() && current.isValid())
        out.push_back(m_proxy->idAt(current.row()));
    std::erase(out, qint64(-1));
    return out;
}

void LibraryWindow::refreshRows(const std::vector<qint64>& clips)
{
    // Library::clip reads every cache entry: for many clips one clips() is cheaper.
    if (clips.size() > 8) {
        const std::set<qint64> wanted(clips.begin(), clips.end());
        for (const library::ClipRow& row : m_lib->clips())
            if (wanted.count(row.id))
                m_model->upsertClip(row);
    } else {
        for (qint64 id : clips)
            if (const std::optional<library::ClipRow> row = m_lib->clip(id))
                m_model->upsertClip(*row);
    }
    updateCounts();
}

template <class F> void LibraryWindow::curate(const std::vector<qint64>& clips, F&& write)
{
    if (!m_lib || clips.empty())
        return;
    try {
        write(std::vector<std::int64_t>(clips.begin(), clips.end()));
        refreshRows(clips);
    } catch (const std::exception& e) {
        statusBar()->showMessage(tr("Not stored: %1").arg(QString::fromUtf8(e.what())), 15000);
    }
}

void LibraryWindow::rateClips(int stars, std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    curate(clips, [&](const std::vector<std::int64_t>& ids) { m_lib->setRating(ids, stars); });
}

void LibraryWindow::toggleLabel(library::ColourLabel label, std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    bool all = true;
    for (qint64 id : clips) {
        const library::ClipRow* row = m_model->clipById(id);
        all = all && row && row->label == label;
    }
    const library::ColourLabel set = all ? library::ColourLabel::None : label;
    curate(clips, [&](const std::vector<std::int64_t>& ids) { m_lib->setLabel(ids, set); });
}

void LibraryWindow::changeTags(const QStringList& add, const QStringList& remove,
                               std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    curate(clips, [&](const std::vector<std::int64_t>& ids) {
        for (const QString& t : add)
            m_lib->addTag(ids, t.toStdString());
        for (const QString& t : remove)
            m_lib->removeTag(ids, t.toStdString());
    });
}

void LibraryWindow::editTags(std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    if (clips.empty() || !m_interactive)
        return;
    // The tags every clip has, as a comma-separated list to edit; only what the user changed
    // is stored (a tag added or removed is one row each).
    std::vector<std::string> common;
    if (const library::ClipRow* first = m_model->clipById(clips.front()))
        common = first->tags;
    for (qint64 id : clips) {
        const library::ClipRow* row = m_model->clipById(id);
        std::erase_if(common, [&](const std::string& t) {
            return !row
                || std::none_of(row->tags.begin(), row->tags.end(),
                                [&](const std::string& o) { return library::sameTag(o, t); });
        });
    }
    QStringList text;
    for (const std::string& t : common)
        text << QString::fromStdString(t);
    bool ok = false;
    const QString edited = QInputDialog::getText(this, tr("Tags"),
        clips.size() == 1 ? tr("Tags, separated by commas:")
                          : tr("Tags of all %1 clips, separated by commas:").arg(clips.size()),
        QLineEdit::Normal, text.join(QStringLiteral(", ")), &ok);
    if (!ok)
        return;
    const TagChanges c = tagChanges(common, edited);
    changeTags(c.add, c.remove, clips);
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

// ---- the clip view ----

bool LibraryWindow::isShowingClip() const { return m_pages->currentIndex() == 1; }

void LibraryWindow::openClip(qint64 clip, int frame)
{
    const library::ClipRow* row = m_model->clipById(clip);
    if (!row || !m_lib)
        return;
    if (!row->problem.empty() || row->missing) {
        statusBar()->showMessage(row->missing ? tr("%1 is missing").arg(QString::fromStdString(row->relPath))
                                              : QString::fromStdString(row->problem), 10000);
        return;
    }
    if (!leaveNotes(clip))
        return;
    m_currentClip = clip;
    if (m_notes && m_notes->isVisible())
        editNotes(); // the editor follows next / previous clip
    m_pendingFrame = frame;
    m_clipLoaded = false;
    m_clipTitle->setText(QStringLiteral("  %1").arg(QString::fromStdString(row->relPath)));
    updateTitle();
    const QModelIndex index = m_proxy->indexOfId(clip);
    m_previousAction->setEnabled(m_proxy->neighbour(clip, -1) >= 0);
    m_nextAction->setEnabled(m_proxy->neighbour(clip, +1) >= 0);
    if (index.isValid())
        m_grid->setCurrentIndex(index);
    m_pages->setCurrentIndex(1);
    m_clipView->setFocus();
    m_currentPath = QString::fromStdString(m_lib->absolutePath(*row));
    // The library's parameters (and the clip's overrides), as the tile's were found with; the
    // cached analysis when its input key still matches, so the clip is not analysed again and
    // shows exactly the tile's keyposes (issue 15).
    Params params;
    try {
        params = m_lib->clipParams(clip);
    } catch (const std::exception& e) {
        statusBar()->showMessage(tr("The library's parameters could not be read: %1")
                                     .arg(QString::fromUtf8(e.what())), 10000);
    }
    std::function<std::shared_ptr<const Analysis>()> stored;
    if (m_readsCachedAnalysis)
        stored = [lib = m_lib, clip, path = m_currentPath.toStdString(), size = row->size,
                     mtime = row->mtimeNs]() -> std::shared_ptr<const Analysis> {
            // Only for the file the row describes: one changed since it was indexed is analysed.
            struct stat st {};
            if (::stat(path.c_str(), &st) != 0 || st.st_size != size
                || std::int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec != mtime)
                return nullptr;
            try {
                if (std::optional<Analysis> a = lib->analysis(clip))
                    return std::make_shared<const Analysis>(std::move(*a));
            } catch (const std::exception&) { // a damaged or busy cache: analyse instead
            }
            return nullptr;
        };
    m_clipDoc->openClip(m_currentPath, params, std::move(stored));
}

bool LibraryWindow::showsCurrentClip() const
{
    return m_currentClip >= 0 && m_lib
        && QFileInfo(m_clipDoc->store()->clipPath()) == QFileInfo(m_currentPath);
}

void LibraryWindow::updateTitle()
{
    // The clip page names the clip (and its unsaved mark, "[*]"); the library page the folder.
    const QString library = m_root.isEmpty()
        ? tr("Keypose Library")
        : tr("%1 — Keypose Library").arg(QDir::toNativeSeparators(m_root));
    if (!isShowingClip()) {
        setWindowTitle(library);
        setWindowModified(false);
        return;
    }
    const library::ClipRow* row = m_model->clipById(m_currentClip);
    const QString clip = row ? QString::fromStdString(row->relPath) : m_clipShell->clipTitle();
    setWindowTitle(tr("%1[*] — %2").arg(clip, library));
    setWindowModified(m_clipShell->hasUnsavedEdits());
}

void LibraryWindow::editClipParams()
{
    if (!m_lib || m_currentClip < 0)
        return;
    const qint64 clip = m_currentClip;
    Params before;
    try {
        before = m_lib->clipParams(clip);
    } catch (const std::exception&) {
    }
    chooseReanalyseParams({clip}); // stored as the clip's overrides; the tile re-analysed
    try {
        const Params after = m_lib->clipParams(clip);
        if (after.list() != before.list() && m_currentClip == clip)
            m_clipDoc->session()->setParams(after); // the open clip the same as its tile
    } catch (const std::exception& e) {
        statusBar()->showMessage(tr("The library's parameters could not be read: %1")
                                     .arg(QString::fromUtf8(e.what())), 10000);
    }
}

void LibraryWindow::onClipReady()
{
    if (!showsCurrentClip())
        return;
    // The edits came from the library database (LibraryEditsBackend) with the clip.
    KeyposeDocument* doc = m_clipDoc->document();
    if (!m_clipLoaded) {
        m_clipLoaded = true;
        if (m_pendingFrame >= 0)
            m_clipDoc->playback()->seekFrame(m_pendingFrame);
        m_pendingFrame = -1;
        m_model->setKeyposes(m_currentClip, doc->keyposes(), !doc->edits().empty());
        emit clipOpened(m_currentClip);
    }
}

void LibraryWindow::onEditsChanged()
{
    if (!m_clipLoaded || !showsCurrentClip())
        return;
    // The tile shows the edit at once; the store writes it to the database right after.
    KeyposeDocument* doc = m_clipDoc->document();
    m_model->setKeyposes(m_currentClip, doc->keyposes(), !doc->edits().empty());
}

void LibraryWindow::onEditsSaved()
{
    if (m_clipLoaded && showsCurrentClip())
        emit editsStored(m_currentClip);
}

void LibraryWindow::showLibrary()
{
    // Leaving the clip view: its edits are stored first (or the person says what to do).
    if (isShowingClip() && !m_clipDoc->confirmDiscardEdits())
        return;
    if (!leaveNotes(-1))
        return;
    m_pages->setCurrentIndex(0);
    // The library as it was left: same scroll position; the clip last shown is selected and,
    // if next / previous walked off the screen, scrolled into view.
    const QModelIndex index = m_proxy->indexOfId(m_currentClip);
    if (index.isValid()) {
        m_grid->setCurrentIndex(index);
        m_grid->scrollTo(index, QAbstractItemView::EnsureVisible);
        m_table->scrollTo(index, QAbstractItemView::EnsureVisible);
    }
    (m_views->currentIndex() == 1 ? static_cast<QWidget*>(m_table) : m_grid)->setFocus();
    m_grid->scheduleThumbnails();
}

void LibraryWindow::walk(int steps)
{
    const qint64 next = m_proxy->neighbour(m_currentClip, steps);
    if (next >= 0)
        openClip(next);
}

void LibraryWindow::nextClip() { walk(+1); }
void LibraryWindow::previousClip() { walk(-1); }

// ---- pose search ----

void LibraryWindow::findSimilar(qint64 clip, int frame, bool mirror)
{
    if (!m_lib || frame < 0)
        return;
    m_similarQuery = {clip, frame, mirror};
    runSimilar();
}

void LibraryWindow::rerunSimilar()
{
    if (m_similarQuery.clip >= 0 && m_views && m_views->currentIndex() == 2)
        runSimilar();
}

void LibraryWindow::runSimilar()
{
    const auto [clip, frame, mirror] = m_similarQuery;
    library::Library::SimilarOptions options = m_similarOptions->options();
    options.mirror = mirror;
    // The shown clips: the filter bar and the folder tree filter the results (issue 17).
    const bool filtered = !(m_proxy->filter() == LibraryFilter {});
    std::unordered_set<qint64> shown;
    if (filtered) {
        for (int r = 0; r < m_proxy->rowCount(); ++r)
            shown.insert(m_proxy->idAt(r));
        options.accept = [&shown](std::int64_t id) { return shown.count(id) > 0; };
    }
    std::vector<library::Library::Match> matches;
    try {
        matches = m_lib->similar(clip, frame, options);
    } catch (const std::exception& e) {
        statusBar()->showMessage(tr("Pose search failed: %1").arg(QString::fromUtf8(e.what())));
        return;
    }
    std::vector<SimilarModel::Result> results;
    for (const auto& m : matches) {
        const library::ClipRow* row = m_model->clipById(m.clip);
        results.push_back({m, row ? QString::fromStdString(row->relPath) : QString::number(m.clip)});
    }
    const library::ClipRow* source = m_model->clipById(clip);
    m_similarTitle->setText(tr("Poses like %1, frame %2%3 — %4 results%5")
                                .arg(source ? QString::fromStdString(source->relPath) : QString())
                                .arg(frame)
                                .arg(mirror ? tr(" (mirrored too)") : QString())
                                .arg(results.size())
                                .arg(filtered ? tr(" from the clips the filters show")
                                              : QString()));
    m_pages->setCurrentIndex(0);
    m_views->setCurrentIndex(2);
    m_similar->showResults(std::move(results));
}

// ---- window ----

void LibraryWindow::showMessage(const QString& title, const QString& text)
{
    m_lastMessage = text;
    if (m_interactive)
        QMessageBox::warning(this, title, text);
}

void LibraryWindow::checkOutsideChanges()
{
    if (!m_lib || m_outsideRows.isRunning())
        return;
    std::uint64_t stamp = 0;
    try {
        stamp = m_lib->userDataStamp();
    } catch (const std::exception&) {
        return; // busy: the next tick asks again
    }
    if (stamp == m_userStamp)
        return;
    m_userStamp = stamp;
    int frames = 0;
    if (m_clipLoaded && showsCurrentClip()) {
        // Merged from here, outside any undo command: the stores read the database again.
        const std::set<int> changed = m_clipDoc->store()->mergeOutside();
        const bool truth = m_clipDoc->truthStore()->mergeOutside();
        frames = int(changed.size());
        if (!changed.empty() || truth) {
            QStringList list;
            for (int f : changed)
                list << QString::number(f);
            statusBar()->showMessage(
                changed.empty()
                    ? tr("Ground truth changed by another Keypose or a script: merged")
                    : tr("Keyposes changed by another Keypose or a script: frame %1 merged")
                          .arg(list.join(QStringLiteral(", "))),
                8000);
        }
    }
    mergeOutsideNote();
    emit outsideChangesMerged(m_currentClip, frames);
    m_outsideRows.setFuture(QtConcurrent::run([lib = m_lib] {
        try {
            return lib->clips();
        } catch (const std::exception&) {
            return std::vector<library::ClipRow> {};
        }
    }));
}

void LibraryWindow::changeEvent(QEvent* event)
{
    QMainWindow::changeEvent(event);
    if (event->type() == QEvent::ActivationChange && isActiveWindow())
        checkOutsideChanges();
}

void LibraryWindow::closeEvent(QCloseEvent* event)
{
    if (!leaveNotes(-1)) {
        event->ignore();
        return;
    }
    m_clipDoc->store()->flush();
    cancelIndexing();
    event->accept();
}

void LibraryWindow::dragEnterEvent(QDragEnterEvent* event)
{
    if (!dirOfUrls(event->mimeData()).isEmpty())
        event->acceptProposedAction();
}

void LibraryWindow::dropEvent(QDropEvent* event)
{
    const QString dir = dirOfUrls(event->mimeData());
    if (dir.isEmpty())
        return;
    event->acceptProposedAction();
    openLibrary(dir);
}

}  // namespace keypose::ui
