#include "ui/main_window.h"

#include "core/formats/asf_amc.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/model/demo_clip.h"
#include "ui/commands/keypose_commands.h"
#include "ui/dialogs/settings_dialog.h"
#include "ui/models/keypose_document.h"
#include "ui/models/keypose_list_export.h"
#include "ui/models/ranking_model.h"
#include "ui/views/descent_plot.h"
#include "ui/views/ranking_view.h"
#include "ui/views/scale_space_plot.h"
#include "ui/views/speed_plot.h"
#include "ui/views/timeline.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/export/thumbnail_renderer.h"
#include "ui/views/keypose_strip.h"
#include "ui/views/skeleton_view.h"
#endif

#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFutureWatcher>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPainter>
#include <QProgressBar>
#include <QSaveFile>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QStyle>
#include <QToolBar>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <chrono>
#include <cmath>

// Resources of a static library must be registered by hand (outside any namespace).
static void initKeyposeResources() { Q_INIT_RESOURCE(keypose); }

namespace keypose::ui {

namespace {

constexpr int kMaxRecent = 10;
const double kSpeeds[] = {0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 4.0};
// Scales offered as F[V,f] overlays; each maps to the analysis' nearest scale.
const double kOverlayHz[] = {8.0, 4.0, 2.0, 1.0, 0.5, 0.2};

bool isClipFile(const QString& path)
{
    const QString suffix = QFileInfo(path).suffix().toLower();
    return suffix == QLatin1String("bvh") || suffix == QLatin1String("amc");
}

double nowMs()
{
    using namespace std::chrono;
    return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}


}  // namespace

struct MainWindow::LoadResult {
    int id = 0;
    bool reanalysis = false;      // same clip, new parameters: keep edits, view and undo history
    std::shared_ptr<const Clip> clip;
    std::shared_ptr<const Analysis> analysis;
    QString path;                 // empty for the demo clip
    QString asfPath;
    KeyposeEdits edits;
    QString editsProblem;         // a sidecar that exists but could not be read
    QString error;                // empty on success
    double milliseconds = 0.0;
};

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), m_document(new KeyposeDocument(this)),
      m_rankingModel(new RankingModel(m_document, this))
{
    initKeyposeResources();
    setWindowIcon(QIcon(QStringLiteral(":/keypose/keypose.svg")));
    setAcceptDrops(true);
    m_timer.setTimerType(Qt::PreciseTimer);
    m_timer.setInterval(8);  // redraw rate only; the position comes from the wall clock
    connect(&m_timer, &QTimer::timeout, this, &MainWindow::tick);

    buildActions();
    buildCentral();
    buildMenus();
    buildToolBar();

    m_progress = new QProgressBar;
    m_progress->setRange(0, 0);  // busy indicator: the analysis reports no fractions
    m_progress->setMaximumWidth(160);
    m_progress->setTextVisible(false);
    m_progress->hide();
    m_frameLabel = new QLabel;
    m_frameLabel->setMinimumWidth(220);
    m_warningsButton = new QToolButton;
    m_warningsButton->setAutoRaise(true);
    m_warningsButton->setIcon(style()->standardIcon(QStyle::SP_MessageBoxWarning));
    m_warningsButton->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    m_warningsButton->hide();
    connect(m_warningsButton, &QToolButton::clicked, this, &MainWindow::showClipInfo);
    statusBar()->addPermanentWidget(m_warningsButton);
    statusBar()->addPermanentWidget(m_progress);
    statusBar()->addPermanentWidget(m_frameLabel);

    connect(m_document, &KeyposeDocument::editsChanged, this, &MainWindow::onEditsChanged);
    connect(m_document->undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);

    m_defaultLayout = saveState();
    restoreSettings();
    updateTitle();
    updateFrameLabel();
}

MainWindow::~MainWindow()
{
    saveSettings();
    // The document is a child and outlives this destructor's body: its undo stack emits
    // cleanChanged while it is torn down, which must not reach this half-destroyed window or
    // the views (UBSan caught the call).
    m_document->undoStack()->disconnect();
    m_document->disconnect();
#ifdef KEYPOSE_HAVE_RENDER
    // The views borrow the clip: detach them before it goes.
    if (m_skeletonView)
        m_skeletonView->setClip(nullptr);
    if (m_strip)
        m_strip->setClip(nullptr);
#endif
}

// ---------------------------------------------------------------------------------------------
// Construction

void MainWindow::buildActions()
{
    auto make = [this](const QString& name, const QString& text, QStyle::StandardPixmap icon,
                       auto slot) {
        auto* a = new QAction(text, this);
        a->setObjectName(QStringLiteral("action") + name);
        if (icon != QStyle::StandardPixmap(-1))
            a->setIcon(style()->standardIcon(icon));
        connect(a, &QAction::triggered, this, slot);
        return a;
    };
    const auto none = QStyle::StandardPixmap(-1);

    m_openAction = make("Open", tr("&Open…"), QStyle::SP_DialogOpenButton, [this] {
        QSettings settings;
        const QString path = QFileDialog::getOpenFileName(
            this, tr("Open Motion Clip"), settings.value("lastDir").toString(),
            tr("Motion clips (*.bvh *.amc);;BVH (*.bvh);;ASF/AMC (*.amc);;All files (*)"));
        if (!path.isEmpty()) {
            settings.setValue("lastDir", QFileInfo(path).absolutePath());
            openClip(path);
        }
    });
    m_openAction->setShortcut(QKeySequence::Open);
    m_openAction->setToolTip(tr("Open a BVH or ASF/AMC clip (Ctrl+O)"));
    m_demoAction = make("Demo", tr("Open &Demo Clip"), none, [this] { openDemo(); });
    m_saveAction = make("Save", tr("&Save Edits"), QStyle::SP_DialogSaveButton,
                        [this] { saveEdits(); });
    m_saveAction->setShortcut(QKeySequence::Save);
    m_saveAsAction = make("SaveAs", tr("Save Edits &As…"), none, [this] { saveEditsAs(); });
    m_saveAsAction->setShortcut(QKeySequence::SaveAs);
    m_exportAction = make("Export", tr("&Export Keyposes…"), none, &MainWindow::showExportDialog);
    m_exportAction->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    m_quitAction = make("Quit", tr("&Quit"), none, &QWidget::close);
    m_quitAction->setShortcut(QKeySequence::Quit);
    m_quitAction->setMenuRole(QAction::QuitRole);

    m_undoAction = m_document->undoStack()->createUndoAction(this, tr("&Undo"));
    m_undoAction->setObjectName("actionUndo");
    m_undoAction->setShortcut(QKeySequence::Undo);
    m_redoAction = m_document->undoStack()->createRedoAction(this, tr("&Redo"));
    m_redoAction->setObjectName("actionRedo");
    m_redoAction->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z),
                                QKeySequence(Qt::CTRL | Qt::Key_Y)});
    m_toggleAction = make("ToggleKeypose", tr("&Toggle Keypose"), none,
                          &MainWindow::toggleKeypose);
    m_toggleAction->setShortcut(Qt::Key_K);
    m_toggleAction->setToolTip(tr("Toggle the keypose of the selected candidate (K)"));
    m_addAction = make("AddKeypose", tr("&Add Keypose at Current Frame"), none,
                       &MainWindow::addKeyposeAtCurrentFrame);
    m_addAction->setShortcuts({QKeySequence(Qt::Key_A), QKeySequence(Qt::Key_Insert)});
    m_addAction->setIconText(tr("Add"));
    m_addAction->setToolTip(tr("Make the current frame a keypose (A)"));
    m_removeAction = make("RemoveKeypose", tr("&Remove Keypose"), none,
                          &MainWindow::removeKeypose);
    m_removeAction->setShortcuts({QKeySequence(QKeySequence::Delete),
                                  QKeySequence(Qt::Key_Backspace)});
    m_removeAction->setIconText(tr("Remove"));
    m_removeAction->setToolTip(tr("Remove the selected keypose (Delete)"));
    m_resetAction = make("ResetEdits", tr("Re&set to Automatic Keyposes"), none,
                         &MainWindow::resetEdits);
    m_resetAction->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_R));
    m_resetAction->setIconText(tr("Reset"));
    m_resetAction->setToolTip(tr("Drop every edit: back to the method's keyposes (undoable)"));
    m_settingsAction = make("Settings", tr("&Method Parameters…"), none,
                            &MainWindow::showSettingsDialog);
    m_settingsAction->setShortcuts({QKeySequence(QKeySequence::Preferences),
                                    QKeySequence(Qt::CTRL | Qt::Key_Comma)});
    m_settingsAction->setMenuRole(QAction::PreferencesRole);

    m_fitAction = make("FitAll", tr("&Fit All"), none, [this] { m_timeAxis->fitAll(); });
    m_fitAction->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
    m_zoomInAction = make("ZoomIn", tr("Zoom &In Time"), none, [this] { m_timeAxis->zoom(1.5); });
    m_zoomInAction->setShortcuts(QKeySequence::ZoomIn);
    m_zoomOutAction = make("ZoomOut", tr("Zoom &Out Time"), none,
                           [this] { m_timeAxis->zoom(1 / 1.5); });
    m_zoomOutAction->setShortcuts(QKeySequence::ZoomOut);
    m_frameAction = make("FrameSkeleton", tr("Frame &Skeleton"), none, [this] {
#ifdef KEYPOSE_HAVE_RENDER
        m_skeletonView->frameSkeleton();
#endif
    });
    m_frameAction->setShortcut(Qt::Key_F);
    m_ghostsAction = make("Ghosts", tr("Keypose &Ghosts"), none, [this](bool on) {
#ifdef KEYPOSE_HAVE_RENDER
        m_skeletonView->setGhostsVisible(on);
#endif
    });
    m_ghostsAction->setCheckable(true);
    m_ghostsAction->setChecked(true);
    m_ghostsAction->setShortcut(Qt::Key_G);
    m_ghostsAction->setToolTip(tr("Show faint keypose ghosts in the 3-D view (G)"));
    m_followAction = make("Follow", tr("&Follow Root"), none, [this](bool on) {
#ifdef KEYPOSE_HAVE_RENDER
        m_skeletonView->setFollowRoot(on);
#endif
    });
    m_followAction->setCheckable(true);
    m_followAction->setShortcut(QKeySequence(Qt::SHIFT | Qt::Key_F));
    m_followAction->setToolTip(tr("The camera follows the character (Shift+F)"));
    m_resetLayoutAction = make("ResetLayout", tr("Reset &Layout"), none, [this] {
        restoreState(m_defaultLayout);
        m_mainSplitter->setSizes({400, 500});
        m_topSplitter->setSizes({1000, 420});
        m_plotSplitter->setSizes({170, 210, 120});
        m_rankSplitter->setSizes({380, 160});
    });

    m_infoAction = make("ClipInfo", tr("Clip &Information…"), QStyle::SP_MessageBoxInformation,
                        &MainWindow::showClipInfo);
    m_infoAction->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_I));
    m_reanalyseAction = make("Reanalyse", tr("&Re-analyse"), QStyle::SP_BrowserReload,
                             [this] { setParams(m_params); });
    m_reanalyseAction->setShortcut(QKeySequence::Refresh);

    m_playAction = make("Play", tr("&Play"), QStyle::SP_MediaPlay, &MainWindow::togglePlaying);
    m_playAction->setShortcut(Qt::Key_Space);
    m_playAction->setToolTip(tr("Play / pause (Space)"));
    m_stepBackAction = make("StepBack", tr("Step &Back"), QStyle::SP_MediaSeekBackward,
                            [this] { stepFrames(-1); });
    m_stepBackAction->setShortcut(Qt::Key_Left);
    m_stepBackAction->setToolTip(tr("Previous frame (Left)"));
    m_stepForwardAction = make("StepForward", tr("Step &Forward"), QStyle::SP_MediaSeekForward,
                               [this] { stepFrames(1); });
    m_stepForwardAction->setShortcut(Qt::Key_Right);
    m_stepForwardAction->setToolTip(tr("Next frame (Right)"));
    m_prevKeyAction = make("PreviousKeypose", tr("Pre&vious Keypose"),
                           QStyle::SP_MediaSkipBackward, [this] { jumpKeypose(-1); });
    m_prevKeyAction->setShortcuts({QKeySequence(Qt::CTRL | Qt::Key_Left),
                                   QKeySequence(Qt::Key_PageUp)});
    m_prevKeyAction->setToolTip(tr("Previous keypose (Ctrl+Left, PgUp)"));
    m_nextKeyAction = make("NextKeypose", tr("&Next Keypose"), QStyle::SP_MediaSkipForward,
                           [this] { jumpKeypose(1); });
    m_nextKeyAction->setShortcuts({QKeySequence(Qt::CTRL | Qt::Key_Right),
                                   QKeySequence(Qt::Key_PageDown)});
    m_nextKeyAction->setToolTip(tr("Next keypose (Ctrl+Right, PgDn)"));
    m_startAction = make("GoStart", tr("Go to &Start"), none, [this] { seekFrame(0); });
    m_startAction->setShortcut(Qt::Key_Home);
    m_endAction = make("GoEnd", tr("Go to &End"), none, [this] {
        seekFrame(m_clip ? int(m_clip->motion.frameCount()) - 1 : 0);
    });
    m_endAction->setShortcut(Qt::Key_End);
    m_fasterAction = make("Faster", tr("F&aster"), none, [this] {
        for (double s : kSpeeds)
            if (s > m_speed + 1e-9)
                return setPlaybackSpeed(s);
    });
    m_fasterAction->setShortcut(Qt::Key_BracketRight);
    m_slowerAction = make("Slower", tr("S&lower"), none, [this] {
        for (auto it = std::rbegin(kSpeeds); it != std::rend(kSpeeds); ++it)
            if (*it < m_speed - 1e-9)
                return setPlaybackSpeed(*it);
    });
    m_slowerAction->setShortcut(Qt::Key_BracketLeft);
    m_loopAction = make("Loop", tr("&Loop"), none, [] {});
    m_loopAction->setCheckable(true);
    m_loopAction->setChecked(true);
    m_loopAction->setShortcut(Qt::Key_L);
    m_loopAction->setToolTip(tr("Loop playback (L)"));

    m_aboutAction = make("About", tr("&About Keypose"), none, [this] {
        QMessageBox::about(
            this, tr("About Keypose"),
            tr("<h3>Keypose %1</h3><p>A browser for motion-capture clips built around an "
               "adaptive keypose extractor: candidates are minima of the body's speed, rated by "
               "how far they persist across a bank of smoothing scales.</p>"
               "<p>Formats: BVH, ASF/AMC.</p>")
                .arg(QCoreApplication::applicationVersion()));
    });
    m_aboutAction->setMenuRole(QAction::AboutRole);
    m_aboutQtAction = make("AboutQt", tr("About &Qt"), none, [] { QApplication::aboutQt(); });
    m_aboutQtAction->setMenuRole(QAction::AboutQtRole);
    for (QAction* a : actions())
        a->setShortcutContext(Qt::WindowShortcut);
    addActions({m_undoAction, m_redoAction});
}

void MainWindow::buildMenus()
{
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(m_openAction);
    m_recentMenu = file->addMenu(tr("Open &Recent"));
    file->addAction(m_demoAction);
    file->addSeparator();
    file->addAction(m_saveAction);
    file->addAction(m_saveAsAction);
    file->addAction(m_exportAction);
    file->addSeparator();
    file->addAction(m_quitAction);
    updateRecentMenu();

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    edit->addAction(m_undoAction);
    edit->addAction(m_redoAction);
    edit->addSeparator();
    edit->addAction(m_toggleAction);
    edit->addAction(m_addAction);
    edit->addAction(m_removeAction);
    edit->addAction(m_resetAction);
    edit->addSeparator();
    edit->addAction(m_settingsAction);

    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->addAction(m_fitAction);
    view->addAction(m_zoomInAction);
    view->addAction(m_zoomOutAction);
    m_filteredMenu = view->addMenu(tr("Filtered &Curves F[V,f]"));
    rebuildFilteredMenu();
    view->addSeparator();
    view->addAction(m_frameAction);
    view->addAction(m_ghostsAction);
    view->addAction(m_followAction);
    view->addSeparator();
    view->addAction(m_resetLayoutAction);

    QMenu* clip = menuBar()->addMenu(tr("&Clip"));
    clip->addAction(m_infoAction);
    clip->addAction(m_reanalyseAction);
    clip->addAction(m_settingsAction);

    QMenu* playback = menuBar()->addMenu(tr("&Playback"));
    playback->addAction(m_playAction);
    playback->addAction(m_stepBackAction);
    playback->addAction(m_stepForwardAction);
    playback->addAction(m_prevKeyAction);
    playback->addAction(m_nextKeyAction);
    playback->addAction(m_startAction);
    playback->addAction(m_endAction);
    playback->addSeparator();
    playback->addAction(m_slowerAction);
    playback->addAction(m_fasterAction);
    playback->addAction(m_loopAction);

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(m_aboutAction);
    help->addAction(m_aboutQtAction);
}

void MainWindow::buildToolBar()
{
    QToolBar* bar = addToolBar(tr("Main"));
    bar->setObjectName("mainToolBar");
    bar->setMovable(false);
    bar->setIconSize(QSize(20, 20));
    bar->addAction(m_openAction);
    bar->addSeparator();
    bar->addAction(m_prevKeyAction);
    bar->addAction(m_stepBackAction);
    bar->addAction(m_playAction);
    bar->addAction(m_stepForwardAction);
    bar->addAction(m_nextKeyAction);
    bar->addSeparator();
    m_speedCombo = new QComboBox;
    m_speedCombo->setToolTip(tr("Playback speed ([ and ])"));
    m_speedCombo->setFocusPolicy(Qt::NoFocus);
    for (double s : kSpeeds)
        m_speedCombo->addItem(QStringLiteral("%1×").arg(s), s);
    m_speedCombo->setCurrentIndex(3);
    connect(m_speedCombo, &QComboBox::activated, this,
            [this](int i) { setPlaybackSpeed(m_speedCombo->itemData(i).toDouble()); });
    bar->addWidget(m_speedCombo);
    for (QAction* a : {m_loopAction, m_followAction, m_ghostsAction}) {
        bar->addAction(a);
        if (auto* button = qobject_cast<QToolButton*>(bar->widgetForAction(a)))
            button->setToolButtonStyle(Qt::ToolButtonTextOnly);
    }
    auto* spacer = new QWidget;
    spacer->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
    bar->addWidget(spacer);
    m_clipInfo = new QLabel;
    m_clipInfo->setObjectName("clipInfo");
    m_clipInfo->setContentsMargins(8, 0, 8, 0);
    bar->addWidget(m_clipInfo);
}

void MainWindow::buildCentral()
{
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView = new SkeletonView;
    m_viewWidget = m_skeletonView;
    connect(m_skeletonView, &SkeletonView::frameDrawn, this, [this] {
        if (m_waitingFirstFrame && m_clip) {
            m_waitingFirstFrame = false;
            // Queued: listeners (screenshots, benchmarks) must not run inside paintGL. The strip's
            // thumbnails were held back so the first frame comes sooner (docs/ui.md).
            QMetaObject::invokeMethod(this, &MainWindow::firstFrameDrawn, Qt::QueuedConnection);
            QMetaObject::invokeMethod(
                this,
                [this] {
                    m_strip->setKeyposes(m_document->keyposes());
                    m_strip->setCurrentFrame(m_frame);
                },
                Qt::QueuedConnection);
        }
    });
    m_strip = new KeyposeStrip;
    m_stripWidget = m_strip;
    connect(m_strip, &KeyposeStrip::frameClicked, this, &MainWindow::seekFrame);
#else
    auto* placeholder = new QLabel(tr("3-D view not built (keypose_render missing)"));
    placeholder->setAlignment(Qt::AlignCenter);
    m_viewWidget = placeholder;
    auto* stripPlaceholder = new QLabel(tr("keypose strip not built"));
    stripPlaceholder->setAlignment(Qt::AlignCenter);
    m_stripWidget = stripPlaceholder;
#endif
    m_viewWidget->setMinimumSize(320, 240);
    m_stripWidget->setMinimumHeight(112);

    // Ranking panel: header with edit buttons, the table, the selected candidate's u(f).
    auto* rankingPanel = new QWidget;
    auto* rankingLayout = new QVBoxLayout(rankingPanel);
    rankingLayout->setContentsMargins(4, 4, 4, 0);
    auto* header = new QHBoxLayout;
    auto* title = new QLabel(tr("<b>Ranking</b>"));
    header->addWidget(title);
    header->addStretch();
    for (QAction* a : {m_addAction, m_removeAction, m_resetAction}) {
        auto* b = new QToolButton;
        b->setDefaultAction(a);
        b->setToolButtonStyle(Qt::ToolButtonTextOnly);
        b->setAutoRaise(true);
        header->addWidget(b);
    }
    rankingLayout->addLayout(header);
    m_rankingView = new RankingView;
    m_rankingView->setModel(m_rankingModel);
    m_rankingView->setObjectName("rankingView");
    m_descentPlot = new DescentPlot(m_document);
    m_descentPlot->setMinimumHeight(120);
    m_rankSplitter = new QSplitter(Qt::Vertical);
    m_rankSplitter->setObjectName("rankSplitter");
    m_rankSplitter->addWidget(m_rankingView);
    m_rankSplitter->addWidget(m_descentPlot);
    m_rankSplitter->setStretchFactor(0, 3);
    m_rankSplitter->setStretchFactor(1, 1);
    rankingLayout->addWidget(m_rankSplitter, 1);
    connect(m_rankingView, &RankingView::rowSelected, this, &MainWindow::onRowSelected);
    connect(m_rankingView, &QAbstractItemView::clicked, this, [this](const QModelIndex& index) {
        // A click on the already selected row seeks again (selectionChanged would not fire).
        seekFrame(m_rankingModel->frameAt(index.row()));
    });

    m_timeAxis = new TimeAxisGroup(this);
    m_timeline = new Timeline(m_document);
    m_speedPlot = new SpeedPlot(m_document);
    m_scalePlot = new ScaleSpacePlot(m_document);
    m_speedPlot->setMinimumHeight(110);
    m_scalePlot->setMinimumHeight(130);
    m_timeAxis->addPlot(m_speedPlot);
    m_timeAxis->addPlot(m_scalePlot);
    connect(m_timeAxis, &TimeAxisGroup::rangeChanged, this,
            [this](const QCPRange& r) { m_timeline->setRange(r.lower, r.upper); });
    for (TimePlot* plot : {static_cast<TimePlot*>(m_speedPlot), static_cast<TimePlot*>(m_scalePlot)})
        connect(plot, &TimePlot::seekRequested, this, &MainWindow::seekTime);
    connect(m_timeline, &Timeline::seekRequested, this, &MainWindow::seekTime);
    connect(m_scalePlot, &ScaleSpacePlot::candidateClicked, this, &MainWindow::selectCandidate);

    m_topSplitter = new QSplitter(Qt::Horizontal);
    m_topSplitter->setObjectName("topSplitter");
    m_topSplitter->addWidget(m_viewWidget);
    m_topSplitter->addWidget(rankingPanel);
    m_topSplitter->setStretchFactor(0, 3);
    m_topSplitter->setStretchFactor(1, 1);

    m_plotSplitter = new QSplitter(Qt::Vertical);
    m_plotSplitter->setObjectName("plotSplitter");
    m_plotSplitter->addWidget(m_speedPlot);
    m_plotSplitter->addWidget(m_scalePlot);
    m_plotSplitter->addWidget(m_stripWidget);
    m_plotSplitter->setStretchFactor(0, 2);
    m_plotSplitter->setStretchFactor(1, 2);
    m_plotSplitter->setStretchFactor(2, 1);
    auto* bottom = new QWidget;
    auto* bottomLayout = new QVBoxLayout(bottom);
    bottomLayout->setContentsMargins(0, 0, 0, 0);
    bottomLayout->setSpacing(0);
    bottomLayout->addWidget(m_timeline);
    bottomLayout->addWidget(m_plotSplitter, 1);

    m_mainSplitter = new QSplitter(Qt::Vertical);
    m_mainSplitter->setObjectName("mainSplitter");
    m_mainSplitter->addWidget(m_topSplitter);
    m_mainSplitter->addWidget(bottom);
    m_mainSplitter->setStretchFactor(0, 5);
    m_mainSplitter->setStretchFactor(1, 4);
    setCentralWidget(m_mainSplitter);
    m_mainSplitter->setSizes({400, 500});
    m_topSplitter->setSizes({1000, 420});
    m_plotSplitter->setSizes({170, 210, 120});
    m_rankSplitter->setSizes({380, 160});
}

void MainWindow::restoreSettings()
{
    QSettings s;
    if (!restoreGeometry(s.value("window/geometry").toByteArray()))
        resize(1440, 940);
    restoreState(s.value("window/state").toByteArray());
    for (QSplitter* sp : {m_mainSplitter, m_topSplitter, m_plotSplitter, m_rankSplitter})
        sp->restoreState(s.value("window/" + sp->objectName()).toByteArray());
    m_loopAction->setChecked(s.value("playback/loop", true).toBool());
    m_ghostsAction->setChecked(s.value("view/ghosts", true).toBool());
    m_followAction->setChecked(s.value("view/follow", false).toBool());
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView->setGhostsVisible(m_ghostsAction->isChecked());
    m_skeletonView->setFollowRoot(m_followAction->isChecked());
#endif
    setPlaybackSpeed(s.value("playback/speed", 1.0).toDouble());
    // Parameters: stored as the same NAME=VALUE text the CLI takes.
    s.beginGroup("params");
    for (const QString& key : s.childKeys()) {
        try {
            m_params.set(key.toStdString(), s.value(key).toString().toStdString());
        } catch (const std::exception&) {
            // A value from an older version that no longer parses: keep the default.
        }
    }
    s.endGroup();
    try {
        m_params.validate();
    } catch (const std::exception&) {
        m_params = Params{};
    }
    m_exportSettings.dir = s.value("export/dir").toString();
    m_exportSettings.size = s.value("export/size", QSize(320, 320)).toSize();
    m_exportSettings.transparent = s.value("export/transparent", false).toBool();
    m_exportSettings.sideView = s.value("export/sideView", true).toBool();
    m_exportSettings.sheet = s.value("export/sheet", true).toBool();
}

void MainWindow::saveSettings() const
{
    QSettings s;
    s.setValue("window/geometry", saveGeometry());
    s.setValue("window/state", saveState());
    for (QSplitter* sp : {m_mainSplitter, m_topSplitter, m_plotSplitter, m_rankSplitter})
        s.setValue("window/" + sp->objectName(), sp->saveState());
    s.setValue("playback/loop", m_loopAction->isChecked());
    s.setValue("playback/speed", m_speed);
    s.setValue("view/ghosts", m_ghostsAction->isChecked());
    s.setValue("view/follow", m_followAction->isChecked());
    s.remove("params");
    s.beginGroup("params");
    for (const auto& [name, value] : m_params.list())
        s.setValue(QString::fromStdString(name), QString::fromStdString(value));
    s.endGroup();
    s.setValue("export/dir", m_exportSettings.dir);
    s.setValue("export/size", m_exportSettings.size);
    s.setValue("export/transparent", m_exportSettings.transparent);
    s.setValue("export/sideView", m_exportSettings.sideView);
    s.setValue("export/sheet", m_exportSettings.sheet);
}

// ---------------------------------------------------------------------------------------------
// Opening and analysing

void MainWindow::openClip(const QString& path, const QString& asfPath)
{
    if (!confirmDiscardEdits())
        return;
    QString asf = asfPath;
    if (asf.isEmpty() && QFileInfo(path).suffix().compare("amc", Qt::CaseInsensitive) == 0) {
        try {
            asf = QString::fromStdString(findAsfFor(path.toStdString()));
        } catch (const ParseError& e) {
            if (!m_interactive) {
                showMessage(tr("Could not open clip"), QString::fromStdString(e.what()), true);
                return;
            }
            asf = QFileDialog::getOpenFileName(
                this, tr("Skeleton for %1").arg(QFileInfo(path).fileName()),
                QFileInfo(path).absolutePath(), tr("ASF skeleton (*.asf);;All files (*)"));
            if (asf.isEmpty())
                return;
        }
    }
    const Params params = m_params;
    startJob(
        [path, asf, params] {
            LoadResult r;
            r.path = path;
            r.asfPath = asf;
            const double t0 = nowMs();
            try {
                LoadOptions options;
                options.asfPath = asf.toStdString();
                auto clip = std::make_shared<Clip>(loadClip(path.toStdString(), options));
                r.analysis = std::make_shared<Analysis>(analyze(*clip, params));
                r.clip = std::move(clip);
                const std::string sidecar = sidecarPath(path.toStdString());
                try {
                    r.edits = loadEdits(sidecar);
                } catch (const std::exception& e) {
                    r.editsProblem = QString::fromStdString(e.what());
                }
            } catch (const std::exception& e) {
                r.error = QString::fromStdString(e.what());
            }
            r.milliseconds = nowMs() - t0;
            return r;
        },
        tr("Opening %1…").arg(QFileInfo(path).fileName()));
}

void MainWindow::openDemo()
{
    if (!confirmDiscardEdits())
        return;
    const Params params = m_params;
    startJob(
        [params] {
            LoadResult r;
            const double t0 = nowMs();
            try {
                auto clip = std::make_shared<Clip>(makeDemoClip());
                r.analysis = std::make_shared<Analysis>(analyze(*clip, params));
                r.clip = std::move(clip);
            } catch (const std::exception& e) {
                r.error = QString::fromStdString(e.what());
            }
            r.milliseconds = nowMs() - t0;
            return r;
        },
        tr("Generating the demo clip…"));
}

void MainWindow::setParams(const Params& params)
{
    m_params = params;
    saveSettings();
    if (!m_clip)
        return;
    std::shared_ptr<const Clip> clip = m_clip;
    const QString path = m_clipPath, asf = m_asfPath;
    startJob(
        [clip, params, path, asf] {
            LoadResult r;
            r.reanalysis = true;
            r.path = path;
            r.asfPath = asf;
            const double t0 = nowMs();
            try {
                r.analysis = std::make_shared<Analysis>(analyze(*clip, params));
                r.clip = clip;
            } catch (const std::exception& e) {
                r.error = QString::fromStdString(e.what());
            }
            r.milliseconds = nowMs() - t0;
            return r;
        },
        tr("Re-analysing…"));
}

void MainWindow::startJob(std::function<LoadResult()> job, const QString& what)
{
    const int id = ++m_jobId;
    m_busy = true;
    m_progress->show();
    statusBar()->showMessage(what);
    auto* watcher = new QFutureWatcher<LoadResult>(this);
    connect(watcher, &QFutureWatcher<LoadResult>::finished, this, [this, watcher, id] {
        LoadResult r = watcher->result();
        watcher->deleteLater();
        if (id != m_jobId)
            return;  // superseded by a later open
        m_busy = false;
        m_progress->hide();
        statusBar()->clearMessage();
        r.id = id;
        applyResult(std::move(r));
    });
    watcher->setFuture(QtConcurrent::run(std::move(job)));
}

void MainWindow::applyResult(LoadResult r)
{
    if (!r.error.isEmpty()) {
        // The parser's message as is (file:line:column: error: ...); what was open stays open.
        const QString name = r.path.isEmpty() ? tr("the demo clip") : QFileInfo(r.path).fileName();
        showMessage(r.reanalysis ? tr("Could not re-analyse") : tr("Could not open %1").arg(name),
                    r.error, true);
        emit loadFailed(r.error);
        return;
    }
    if (r.reanalysis) {
        m_document->setAnalysis(r.analysis);
        statusBar()->showMessage(tr("Re-analysed in %1 ms").arg(r.milliseconds, 0, 'f', 0), 4000);
    } else {
        setPlaying(false);
        std::shared_ptr<const Clip> previous = m_clip;
        m_clip = r.clip;
        m_clipPath = r.path;
        m_asfPath = r.asfPath;
        m_selectedCandidate = -1;
        m_saveError.clear();
        m_saveErrorShown = false;
        m_storedEdits = r.edits;
#ifdef KEYPOSE_HAVE_RENDER
        m_waitingFirstFrame = true;
        m_skeletonView->setClip(m_clip.get());
        m_strip->setClip(m_clip.get());
#endif
        previous.reset();
        m_document->reset(r.analysis, r.edits);
        const double duration = std::max(1, r.analysis->frames - 1) / r.analysis->fps;
        m_timeAxis->setDuration(duration);
        m_timeAxis->fitAll();
#ifdef KEYPOSE_HAVE_RENDER
        m_skeletonView->frameSkeleton();
#endif
        m_frame = -1;
        seekFrame(r.analysis->firstFrame);
        if (!r.path.isEmpty())
            addRecentFile(r.path);
        statusBar()->showMessage(
            tr("Opened %1 in %2 ms").arg(QString::fromStdString(m_clip->name()))
                .arg(r.milliseconds, 0, 'f', 0), 5000);
        if (!r.editsProblem.isEmpty())
            showMessage(tr("Edits not read"),
                        tr("The saved edits for this clip could not be read and were ignored; "
                           "the file will be replaced on the next edit.\n\n%1")
                            .arg(r.editsProblem),
                        false);
    }
    const size_t warnings = m_clip->warnings.size() + r.analysis->warnings.size();
    m_warningsButton->setVisible(warnings > 0);
    m_warningsButton->setText(tr("%n warning(s)", nullptr, int(warnings)));
    rebuildFilteredMenu();
    applyFilteredScales();
    updateClipInfo();
    updateTitle();
    emit clipReady();
#ifndef KEYPOSE_HAVE_RENDER
    emit firstFrameDrawn();
#endif
}

// ---------------------------------------------------------------------------------------------
// Time and playback

void MainWindow::seekFrame(int frame)
{
    if (!m_clip)
        return;
    const int last = int(m_clip->motion.frameCount()) - 1;
    frame = std::clamp(frame, 0, std::max(0, last));
    if (m_timer.isActive() && !m_ticking) {
        // Seeking while playing continues from the new place.
        m_playOrigin = frame;
        m_clock.restart();
    }
    if (frame == m_frame)
        return;
    m_frame = frame;
    const double t = m_document->analysis() ? m_document->analysis()->timeOf(frame) : 0.0;
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView->setFrame(frame);
    m_strip->setCurrentFrame(frame);
#endif
    m_speedPlot->setCursorTime(t);
    m_scalePlot->setCursorTime(t);
    m_timeline->setCursorTime(t);
    // Keep the cursor in sight while playing or stepping in a zoomed-in view: page the range.
    const QCPRange r = m_timeAxis->range();
    if (t < r.lower || t > r.upper)
        m_timeAxis->setRange(QCPRange(t - 0.1 * r.size(), t + 0.9 * r.size()));
    updateFrameLabel();
}

void MainWindow::seekTime(double seconds)
{
    if (const Analysis* a = m_document->analysis())
        seekFrame(int(std::lround(seconds * a->fps)));
}

void MainWindow::setPlaying(bool on)
{
    if (on == m_timer.isActive())
        return;
    if (on) {
        if (!m_clip)
            return;
        const int last = int(m_clip->motion.frameCount()) - 1;
        if (m_frame >= last)
            seekFrame(0);
        m_playOrigin = m_frame;
        m_clock.start();
        m_timer.start();
    } else {
        m_timer.stop();
    }
    m_playAction->setText(on ? tr("&Pause") : tr("&Play"));
    m_playAction->setIcon(style()->standardIcon(on ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
}

void MainWindow::togglePlaying() { setPlaying(!m_timer.isActive()); }

void MainWindow::setPlaybackSpeed(double factor)
{
    factor = std::clamp(factor, 0.1, 4.0);
    if (m_timer.isActive()) {
        // Rebase so the position does not jump when the rate changes.
        m_playOrigin += m_clock.restart() / 1000.0 * (m_clip ? m_clip->motion.fps() : 0) * m_speed;
    }
    m_speed = factor;
    int best = 0;
    for (int i = 0; i < m_speedCombo->count(); ++i)
        if (std::fabs(m_speedCombo->itemData(i).toDouble() - factor) <
            std::fabs(m_speedCombo->itemData(best).toDouble() - factor))
            best = i;
    m_speedCombo->setCurrentIndex(best);
    updateFrameLabel();
}

void MainWindow::tick()
{
    if (!m_clip)
        return setPlaying(false);
    const double fps = m_clip->motion.fps();
    const int count = int(m_clip->motion.frameCount());
    double position = m_playOrigin + m_clock.elapsed() / 1000.0 * fps * m_speed;
    if (position > count - 1) {
        if (m_loopAction->isChecked()) {
            position = std::fmod(position, double(count));
            m_playOrigin = position;
            m_clock.restart();
        } else {
            seekFrame(count - 1);
            setPlaying(false);
            return;
        }
    }
    m_ticking = true;  // the clock is the source of truth: seekFrame must not rebase it
    seekFrame(int(std::floor(position)));
    m_ticking = false;
}

void MainWindow::stepFrames(int delta)
{
    setPlaying(false);
    seekFrame(m_frame + delta);
}

void MainWindow::jumpKeypose(int direction)
{
    const std::vector<int>& keys = m_document->keyposes();
    if (keys.empty())
        return;
    setPlaying(false);
    if (direction > 0) {
        auto it = std::upper_bound(keys.begin(), keys.end(), m_frame);
        seekFrame(it != keys.end() ? *it : keys.front());
    } else {
        auto it = std::lower_bound(keys.begin(), keys.end(), m_frame);
        seekFrame(it != keys.begin() ? *std::prev(it) : keys.back());
    }
}

// ---------------------------------------------------------------------------------------------
// Selection and edits

void MainWindow::onRowSelected(int row)
{
    const QModelIndex index = m_rankingModel->index(row, 0);
    const int candidate = row >= 0 ? index.data(RankingModel::CandidateRole).toInt() : -1;
    m_selectedCandidate = candidate;
    m_speedPlot->setSelectedCandidate(candidate);
    m_scalePlot->setSelectedCandidate(candidate);
    m_descentPlot->setSelectedCandidate(candidate);
    if (row >= 0)
        seekFrame(m_rankingModel->frameAt(row));
}

void MainWindow::selectCandidate(int candidate)
{
    m_rankingView->selectRow(m_rankingModel->rowOfCandidate(candidate));
}

void MainWindow::toggleKeypose()
{
    if (!m_document->analysis())
        return;
    const int row = m_rankingView->selectedRow();
    const int frame = row >= 0 ? m_rankingModel->frameAt(row) : m_frame;
    m_document->undoStack()->push(
        new SetKeyposeCommand(m_document, frame, !m_document->isKeypose(frame)));
}

void MainWindow::addKeyposeAtCurrentFrame()
{
    if (!m_document->analysis())
        return;
    if (m_document->isKeypose(m_frame)) {
        statusBar()->showMessage(tr("Frame %1 is already a keypose").arg(m_frame), 3000);
        return;
    }
    m_document->undoStack()->push(new SetKeyposeCommand(m_document, m_frame, true));
    // Select the new keypose's row so K/Delete act on it next.
    m_rankingView->selectRow(m_rankingModel->rowOfFrame(m_frame));
}

void MainWindow::removeKeypose()
{
    if (!m_document->analysis())
        return;
    const int row = m_rankingView->selectedRow();
    int frame = row >= 0 ? m_rankingModel->frameAt(row) : m_frame;
    if (!m_document->isKeypose(frame))
        frame = m_frame;
    if (!m_document->isKeypose(frame)) {
        statusBar()->showMessage(tr("No keypose selected or at frame %1").arg(m_frame), 3000);
        return;
    }
    m_document->undoStack()->push(new SetKeyposeCommand(m_document, frame, false));
}

void MainWindow::resetEdits()
{
    if (m_document->edits().empty())
        return;
    m_document->undoStack()->push(new ResetEditsCommand(m_document));
}

void MainWindow::onEditsChanged()
{
    const std::vector<int>& keys = m_document->keyposes();
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView->setKeyposeFrames(keys);
    if (!m_waitingFirstFrame)
        m_strip->setKeyposes(keys);
#endif
    m_resetAction->setEnabled(!m_document->edits().empty());
    updateClipInfo();
    // Store every edit at once (docs/ui.md): nothing to lose on a crash.
    if (m_document->edits() != m_storedEdits && !m_clipPath.isEmpty())
        saveEdits();
    updateTitle();
}

QImage MainWindow::snapshot()
{
    QImage image = grab().toImage();
#ifdef KEYPOSE_HAVE_RENDER
    if (m_skeletonView && m_skeletonView->isVisible()) {
        const QImage view = m_skeletonView->grabFramebuffer();
        if (!view.isNull()) {
            QPainter painter(&image);
            painter.drawImage(
                QRect(m_skeletonView->mapTo(this, QPoint(0, 0)), m_skeletonView->size()), view);
        }
    }
#endif
    return image;
}

bool MainWindow::hasUnsavedEdits() const { return m_document->edits() != m_storedEdits; }

QString MainWindow::sidecarFile() const
{
    return m_clipPath.isEmpty() ? QString()
                                : QString::fromStdString(sidecarPath(m_clipPath.toStdString()));
}

bool MainWindow::writeSidecar(const QString& path, QString* error)
{
    const std::string clipName = m_clip ? m_clip->name() : std::string("demo");
    const QByteArray text =
        QByteArray::fromStdString(editsToJsonText(clipName, m_document->edits()));
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly) || file.write(text) != text.size() || !file.commit()) {
        *error = file.errorString();
        const QFileInfo dir(QFileInfo(path).absolutePath());
        if (!dir.isWritable())
            *error = tr("the folder %1 is read-only").arg(dir.absoluteFilePath());
        return false;
    }
    return true;
}

bool MainWindow::saveEdits()
{
    if (!m_clip)
        return false;
    if (m_clipPath.isEmpty())
        return saveEditsAs();
    QString error;
    const QString path = sidecarFile();
    if (!writeSidecar(path, &error)) {
        m_saveError = error;
        updateTitle();
        statusBar()->showMessage(tr("Edits NOT saved: %1").arg(error));
        // Say it once per clip in a dialog; afterwards the title's "*" and the status bar keep
        // saying it, without a dialog on every click.
        if (!m_saveErrorShown) {
            m_saveErrorShown = true;
            showMessage(tr("Edits not saved"),
                        tr("Your keypose edits could not be saved to %1: %2.\n\nThey are kept in "
                           "memory while the clip is open. Use File ▸ Save Edits As… to store "
                           "them elsewhere.")
                            .arg(QDir::toNativeSeparators(path), error),
                        true);
        }
        return false;
    }
    m_saveError.clear();
    m_saveErrorShown = false;
    m_storedEdits = m_document->edits();
    m_document->undoStack()->setClean();
    updateTitle();
    emit editsSaved(path);
    return true;
}

bool MainWindow::saveEditsAs()
{
    if (!m_clip)
        return false;
    const QString start = m_clipPath.isEmpty() ? QDir::homePath() + "/demo.keypose.json"
                                               : sidecarFile();
    const QString path = QFileDialog::getSaveFileName(this, tr("Save Edits As"), start,
                                                      tr("Keypose edits (*.json)"));
    if (path.isEmpty())
        return false;
    QString error;
    if (!writeSidecar(path, &error)) {
        showMessage(tr("Edits not saved"), tr("Could not write %1: %2").arg(path, error), true);
        return false;
    }
    // A copy elsewhere does not make the sidecar current, except for the demo clip, which has
    // no sidecar: there the copy is the only store.
    if (m_clipPath.isEmpty() || path == sidecarFile()) {
        m_storedEdits = m_document->edits();
        m_saveError.clear();
    }
    statusBar()->showMessage(tr("Edits saved to %1").arg(path), 5000);
    updateTitle();
    return true;
}

bool MainWindow::confirmDiscardEdits()
{
    if (!m_clip || !hasUnsavedEdits() || !m_interactive)
        return true;
    const auto answer = QMessageBox::warning(
        this, tr("Unsaved Edits"),
        tr("The keypose edits of %1 are not saved%2.")
            .arg(QString::fromStdString(m_clip->name()),
                 m_saveError.isEmpty() ? QString() : tr(" (%1)").arg(m_saveError)),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    if (answer == QMessageBox::Save)
        return m_clipPath.isEmpty() || !m_saveError.isEmpty() ? saveEditsAs() : saveEdits();
    return answer == QMessageBox::Discard;
}

// ---------------------------------------------------------------------------------------------
// Export

QStringList MainWindow::exportKeyposes(const ExportSettings& settings)
{
    if (!m_clip || !m_document->analysis())
        throw std::runtime_error(tr("No clip is open").toStdString());
    QDir dir(settings.dir);
    if (!dir.mkpath(QStringLiteral(".")))
        throw std::runtime_error(tr("Cannot create the folder %1").arg(settings.dir).toStdString());
    QStringList written;
    const std::vector<int>& frames = m_document->keyposes();
#ifdef KEYPOSE_HAVE_RENDER
    if (settings.thumbnails && !frames.empty()) {
        ThumbnailOptions options;
        options.size = settings.size;
        options.transparent = settings.transparent;
        options.background = settings.background;
        options.sideView = settings.sideView;
#ifdef KEYPOSE_HAVE_RENDER
        if (!settings.sideView && m_skeletonView) {
            const QMatrix4x4 view = m_skeletonView->viewMatrix();
            std::copy(view.constData(), view.constData() + 16, options.viewMatrix);
            options.fovYDegrees = m_skeletonView->fovYDegrees();
        }
#endif
        written += exportThumbnails(*m_clip, frames, settings.dir, options, settings.sheet);
    }
#else
    if (settings.thumbnails)
        throw std::runtime_error(tr("Thumbnails need the 3-D renderer, not in this build")
                                     .toStdString());
#endif
    auto writeText = [&](const QString& name, const QString& text) {
        QSaveFile file(dir.filePath(name));
        const QByteArray bytes = text.toUtf8();
        if (!file.open(QIODevice::WriteOnly) || file.write(bytes) != bytes.size() ||
            !file.commit())
            throw std::runtime_error(
                tr("Cannot write %1: %2").arg(dir.filePath(name), file.errorString()).toStdString());
        written << dir.filePath(name);
    };
    const QString base = QFileInfo(QString::fromStdString(m_clip->name())).completeBaseName();
    if (settings.json)
        writeText(base + QStringLiteral("_keyposes.json"), keyposeListJson(*m_document));
    if (settings.csv)
        writeText(base + QStringLiteral("_keyposes.csv"), keyposeListCsv(*m_document));
    return written;
}

void MainWindow::showExportDialog()
{
    if (!m_clip)
        return;
    ExportSettings initial = m_exportSettings;
    if (initial.dir.isEmpty())
        initial.dir = m_clipPath.isEmpty()
                          ? QDir::homePath() + "/keyposes"
                          : QFileInfo(m_clipPath).absolutePath() + "/" +
                                QFileInfo(m_clipPath).completeBaseName() + "_keyposes";
    ExportDialog dialog(initial, int(m_document->keyposes().size()), m_skeletonView != nullptr, this);
    if (dialog.exec() != QDialog::Accepted)
        return;
    m_exportSettings = dialog.settings();
    QApplication::setOverrideCursor(Qt::WaitCursor);
    try {
        const QStringList files = exportKeyposes(m_exportSettings);
        QApplication::restoreOverrideCursor();
        statusBar()->showMessage(
            tr("Exported %1 file(s) to %2").arg(files.size()).arg(m_exportSettings.dir), 6000);
    } catch (const std::exception& e) {
        QApplication::restoreOverrideCursor();
        showMessage(tr("Export failed"), QString::fromStdString(e.what()), true);
    }
    saveSettings();
}

void MainWindow::showSettingsDialog()
{
    SettingsDialog dialog(m_params, this);
    if (dialog.exec() == QDialog::Accepted)
        setParams(dialog.params());
}

// ---------------------------------------------------------------------------------------------
// Chrome

void MainWindow::updateTitle()
{
    QString name = m_clip ? QString::fromStdString(m_clip->name()) : tr("No clip");
    if (m_clip && m_clipPath.isEmpty())
        name = tr("Demo walk (generated)");
    // "[*]" is where Qt puts the unsaved mark.
    setWindowTitle(name + QStringLiteral("[*] — Keypose"));
    setWindowModified(m_clip && hasUnsavedEdits());
    m_saveAction->setEnabled(m_clip != nullptr);
    m_saveAsAction->setEnabled(m_clip != nullptr);
    m_exportAction->setEnabled(m_clip != nullptr);
}

void MainWindow::updateClipInfo()
{
    const Analysis* a = m_document->analysis();
    if (!m_clip || !a) {
        m_clipInfo->setText(tr("no clip"));
        return;
    }
    const QString name = m_clipPath.isEmpty() ? tr("demo walk")
                                              : QString::fromStdString(m_clip->name());
    m_clipInfo->setText(tr("%1 · %2 fps · %3 fr · %4 kp")
                            .arg(name)
                            .arg(a->fps, 0, 'g', 4)
                            .arg(a->frames)
                            .arg(m_document->keyposes().size()));
    m_clipInfo->setToolTip(tr("%1 candidates, %2 clusters; analysed in %3 ms")
                               .arg(a->candidates.size())
                               .arg(a->clustering.count)
                               .arg(a->timings.total, 0, 'f', 0));
}

void MainWindow::updateFrameLabel()
{
    const Analysis* a = m_document->analysis();
    if (!m_clip || !a) {
        m_frameLabel->clear();
        return;
    }
    m_frameLabel->setText(tr("frame %1 / %2 · %3 s · %4×")
                              .arg(m_frame)
                              .arg(a->frames - 1)
                              .arg(a->timeOf(m_frame), 0, 'f', 3)
                              .arg(m_speed));
}

void MainWindow::addRecentFile(const QString& path)
{
    QSettings s;
    QStringList recent = s.value("recentFiles").toStringList();
    const QString absolute = QFileInfo(path).absoluteFilePath();
    recent.removeAll(absolute);
    recent.prepend(absolute);
    while (recent.size() > kMaxRecent)
        recent.removeLast();
    s.setValue("recentFiles", recent);
    updateRecentMenu();
}

void MainWindow::updateRecentMenu()
{
    m_recentMenu->clear();
    const QStringList recent = QSettings().value("recentFiles").toStringList();
    int n = 0;
    for (const QString& path : recent) {
        ++n;
        QAction* a = m_recentMenu->addAction(
            QStringLiteral("&%1 %2").arg(n % 10).arg(QFileInfo(path).fileName()),
            this, [this, path] { openClip(path); });
        a->setToolTip(path);
        a->setStatusTip(path);
        a->setEnabled(QFileInfo::exists(path));
    }
    if (recent.isEmpty())
        m_recentMenu->addAction(tr("(none)"))->setEnabled(false);
    m_recentMenu->addSeparator();
    m_recentMenu->addAction(tr("&Clear List"), this, [this] {
        QSettings().remove("recentFiles");
        updateRecentMenu();
    });
}

void MainWindow::rebuildFilteredMenu()
{
    const QStringList checked = QSettings().value("view/filtered").toStringList();
    m_filteredMenu->clear();
    for (double hz : kOverlayHz) {
        QAction* a = m_filteredMenu->addAction(tr("near %1 Hz").arg(hz));
        a->setCheckable(true);
        a->setData(hz);
        a->setChecked(checked.contains(QString::number(hz)));
        connect(a, &QAction::toggled, this, [this] {
            QStringList on;
            for (QAction* x : m_filteredMenu->actions())
                if (x->isChecked())
                    on << QString::number(x->data().toDouble());
            QSettings().setValue("view/filtered", on);
            applyFilteredScales();
        });
    }
}

void MainWindow::applyFilteredScales()
{
    const Analysis* a = m_document->analysis();
    std::vector<double> hz;
    for (QAction* x : m_filteredMenu->actions()) {
        if (!x->isChecked() || !a || a->scales.empty())
            continue;
        // The analysis' own scale nearest (in log f) to the menu's value.
        const double want = x->data().toDouble();
        double best = a->scales.front().hz;
        for (const ScaleLevel& level : a->scales)
            if (std::fabs(std::log(level.hz / want)) < std::fabs(std::log(best / want)))
                best = level.hz;
        if (std::find(hz.begin(), hz.end(), best) == hz.end())
            hz.push_back(best);
    }
    m_speedPlot->setFilteredScales(hz);
}

void MainWindow::showMessage(const QString& title, const QString& text, bool error)
{
    m_lastMessage = text;
    if (!m_interactive) {
        statusBar()->showMessage(text, 8000);
        return;
    }
    if (error)
        QMessageBox::critical(this, title, text);
    else
        QMessageBox::warning(this, title, text);
}

void MainWindow::showClipInfo()
{
    const Analysis* a = m_document->analysis();
    if (!m_clip || !a)
        return;
    QString html = tr("<h3>%1</h3><table>").arg(QString::fromStdString(m_clip->name()).toHtmlEscaped());
    auto row = [&html](const QString& k, const QString& v) {
        html += QStringLiteral("<tr><td><b>%1</b>&nbsp;</td><td>%2</td></tr>").arg(k, v);
    };
    row(tr("File"), m_clipPath.isEmpty() ? tr("generated") : m_clipPath.toHtmlEscaped());
    if (!m_asfPath.isEmpty())
        row(tr("Skeleton"), m_asfPath.toHtmlEscaped());
    row(tr("Frames"), tr("%1 at %2 fps (%3 s)").arg(a->frames).arg(a->fps)
                          .arg((a->frames - 1) / a->fps, 0, 'f', 2));
    row(tr("Analysed"), tr("frames %1–%2").arg(a->firstFrame).arg(a->lastFrame));
    row(tr("Joints"), QString::number(m_clip->skeleton.jointCount()));
    row(tr("Scales"), tr("%1 from %2 to %3 Hz").arg(a->scales.size()).arg(a->params.fmax)
                          .arg(a->params.fmin));
    row(tr("Candidates"), QString::number(a->candidates.size()));
    row(tr("Clusters"), QString::number(a->clustering.count));
    row(tr("Keyposes"), tr("%1 automatic, %2 after edits").arg(a->keyposes.size())
                            .arg(m_document->keyposes().size()));
    row(tr("Edits file"), m_clipPath.isEmpty() ? tr("none (generated clip)")
                                               : sidecarFile().toHtmlEscaped());
    html += QStringLiteral("</table>");
    Warnings all = m_clip->warnings;
    all.insert(all.end(), a->warnings.begin(), a->warnings.end());
    if (!all.empty()) {
        html += tr("<h4>Warnings</h4><ul>");
        for (const Warning& w : all)
            html += QStringLiteral("<li>%1%2</li>")
                        .arg(w.line > 0 ? tr("line %1: ").arg(w.line) : QString(),
                             QString::fromStdString(w.message).toHtmlEscaped());
        html += QStringLiteral("</ul>");
    }
    QMessageBox box(QMessageBox::Information, tr("Clip Information"), html, QMessageBox::Ok, this);
    box.setTextFormat(Qt::RichText);
    box.exec();
}

void MainWindow::closeEvent(QCloseEvent* event)
{
    if (!confirmDiscardEdits()) {
        event->ignore();
        return;
    }
    saveSettings();
    event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event)
{
    if (event->mimeData()->hasUrls())
        for (const QUrl& url : event->mimeData()->urls())
            if (url.isLocalFile() && isClipFile(url.toLocalFile())) {
                event->acceptProposedAction();
                return;
            }
}

void MainWindow::dropEvent(QDropEvent* event)
{
    for (const QUrl& url : event->mimeData()->urls())
        if (url.isLocalFile() && isClipFile(url.toLocalFile())) {
            event->acceptProposedAction();
            openClip(url.toLocalFile());
            return;
        }
}

}  // namespace keypose::ui
