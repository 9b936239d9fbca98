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
#include "ui/models/keypose_document.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_document.h"
#include "ui/session/clip_shell.h"
#include "ui/session/clip_view.h"
#include "core/library/library_home.h"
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

namespace {

constexpr int kMaxRecent = 10;
const char* const kRecentKey = "library/recent";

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
        const auto png = lib->thumbnails().thumbnail(id, frame, size);
        if (!png)
            return std::nullopt;
        return QByteArray(reinterpret_cast<const char*>(png->data()), qsizetype(png->size()));
    };
    source.store = [holder](std::int64_t id, int frame, int size, const QByteArray& png) {
        std::shared_ptr<library::Library> lib = holder->get();
        if (lib)
            lib->thumbnails().storeThumbnail(id, frame, size,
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
    m_clipDoc->annotations()->setHome(std::make_shared<library::LibraryHome>(m_lib));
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
            lib->poses().prepareSearch();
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
        const AnnotationStore::Merged merged = m_clipDoc->annotations()->mergeOutside();
        const std::set<int>& changed = merged.frames;
        const bool truth = merged.truth;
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
    m_clipDoc->annotations()->flush(AnnotationKind::Edits);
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
