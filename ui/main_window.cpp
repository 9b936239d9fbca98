#include "ui/main_window.h"

#include "ui/session/bvh_export.h"

#include "ui/dialogs/help_menu.h"
#include <set>


#include "core/keypose/analysis.h"
#include "core/kinematics/role_mapping_store.h"
#include "ui/dialogs/clip_health_dialog.h"
#include "ui/dialogs/settings_dialog.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_session.h"
#include "ui/session/annotation_store.h"
#include "ui/session/playback_controller.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>
#include <QStyle>
#include <QToolBar>
#include <QToolButton>
#include <QUndoStack>
#include <cmath>

// Resources of a static library must be registered by hand (outside any namespace).
static void initKeyposeResources()
{
    Q_INIT_RESOURCE(keypose);
}

namespace keypose::ui {

namespace {

constexpr int kMaxRecent = 10;

bool isClipFile(const QString& path)
{
    const QString suffix = QFileInfo(path).suffix().toLower();
    return suffix == QLatin1String("bvh") || suffix == QLatin1String("amc")
        || suffix == QLatin1String("gltf") || suffix == QLatin1String("glb")
        || suffix == QLatin1String("fbx");
}

} // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent)
    , m_view(new ClipView(this))
{
    initKeyposeResources();
    setWindowIcon(QIcon(QStringLiteral(":/keypose/keypose.svg")));
    setAcceptDrops(true);
    setCentralWidget(m_view);
    // Role mappings set in Clip ▸ Info, remembered per skeleton in the per-user data folder.
    m_mappings = std::make_shared<RoleMappingStore>(
        QStandardPaths::writableLocation(QStandardPaths::AppDataLocation).toStdString());
    m_view->session()->setMappingStore(m_mappings);

    buildActions();
    buildMenus();
    buildToolBar();
    buildStatusBar();
    connectView();

    m_defaultLayout = saveState();
    restoreSettings();
    updateTitle();
    updateFrameLabel();
}

MainWindow::~MainWindow()
{
    saveSettings();
    // The view's parts outlive this body: nothing of theirs may reach this half-destroyed window.
    m_view->document()->undoStack()->disconnect(this);
    m_view->document()->disconnect(this);
    m_view->session()->disconnect(this);
    m_view->annotations()->disconnect(this);
    m_view->playback()->disconnect(this);
    m_view->disconnect(this);
}

// ---------------------------------------------------------------------------------------------
// Construction

void MainWindow::buildActions()
{
    auto make = [this](const char* name, const QString& text, QStyle::StandardPixmap icon) {
        auto* a = new QAction(text, this);
        a->setObjectName(QStringLiteral("action") + QLatin1String(name));
        if (icon != QStyle::StandardPixmap(-1))
            a->setIcon(style()->standardIcon(icon));
        a->setShortcutContext(Qt::WindowShortcut);
        return a;
    };
    const auto none = QStyle::StandardPixmap(-1);
    m_openAction = make("Open", tr("&Open…"), QStyle::SP_DialogOpenButton);
    m_openAction->setShortcut(QKeySequence::Open);
    m_openAction->setToolTip(tr("Open a BVH, ASF/AMC, glTF or FBX clip (Ctrl+O)"));
    connect(m_openAction, &QAction::triggered, this, [this] {
        QSettings settings;
        const QString path = QFileDialog::getOpenFileName(this, tr("Open Motion Clip"),
            settings.value("lastDir").toString(),
            tr("Motion clips (*.bvh *.amc *.gltf *.glb *.fbx);;BVH (*.bvh);;ASF/AMC (*.amc);;"
               "glTF (*.gltf *.glb);;FBX (*.fbx);;All files (*)"));
        if (!path.isEmpty()) {
            settings.setValue("lastDir", QFileInfo(path).absolutePath());
            openClip(path);
        }
    });
    m_demoAction = make("Demo", tr("Open &Demo Clip"), none);
    connect(m_demoAction, &QAction::triggered, this, &MainWindow::openDemo);
    m_quitAction = make("Quit", tr("&Quit"), none);
    m_quitAction->setShortcut(QKeySequence::Quit);
    m_quitAction->setMenuRole(QAction::QuitRole);
    connect(m_quitAction, &QAction::triggered, this, &QWidget::close);
    addActions({ m_openAction, m_demoAction, m_quitAction });

    ClipActions* a = m_view->clipActions();
    connect(a->save, &QAction::triggered, this, &MainWindow::saveEdits);
    connect(a->saveAs, &QAction::triggered, this, &MainWindow::saveEditsAs);
    connect(a->exportKeyposes, &QAction::triggered, this, &MainWindow::showExportDialog);
    connect(a->settings, &QAction::triggered, this, &MainWindow::showSettingsDialog);
    connect(a->info, &QAction::triggered, this, &MainWindow::showClipInfo);
    connect(a->resetLayout, &QAction::triggered, this, [this] { restoreState(m_defaultLayout); });
}

void MainWindow::buildMenus()
{
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(m_openAction);
    m_openFolderAction = file->addAction(tr("Open &Folder as Library…"), this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, tr("Open Folder as Library"));
        if (!dir.isEmpty() && m_openFolder)
            m_openFolder(dir);
    });
    m_openFolderAction->setObjectName("actionOpenFolder");
    m_openFolderAction->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O));
    m_openFolderAction->setVisible(false);  // until setFolderOpener()
    m_recentMenu = file->addMenu(tr("Open &Recent"));
    file->addAction(m_demoAction);
    file->addSeparator();
    m_view->clipActions()->fillFileMenu(file);
    // The clip as BVH, the keyposes as keyframes (what the user sees: edits applied).
    m_bvhExport = new BvhExportMenu(this, file, [this] {
        return BvhExportSource{ document()->sharedClip(), clipPath(), document()->keyposes() };
    });
    for (auto signal : { &KeyposeDocument::clipChanged, &KeyposeDocument::analysisChanged,
             &KeyposeDocument::editsChanged })
        connect(document(), signal, m_bvhExport, &BvhExportMenu::updateEnabled);
    file->addSeparator();
    file->addAction(m_quitAction);
    updateRecentMenu();
    m_view->clipActions()->fillMenuBar(menuBar(), m_view->filteredCurvesMenu());
    addHelpMenu(this);  // shared with the library window (issue 17)
}

void MainWindow::buildToolBar()
{
    ClipActions* a = m_view->clipActions();
    QToolBar* bar = addToolBar(tr("Main"));
    bar->setObjectName("mainToolBar");
    bar->setMovable(false);
    bar->setIconSize(QSize(20, 20));
    bar->addAction(m_openAction);
    bar->addSeparator();
    a->fillToolBar(bar);
    bar->addSeparator();
    m_speedCombo = new QComboBox;
    m_speedCombo->setToolTip(tr("Playback speed ([ and ])"));
    m_speedCombo->setFocusPolicy(Qt::NoFocus);
    for (double s : PlaybackController::kRates)
        m_speedCombo->addItem(QStringLiteral("%1×").arg(s), s);
    m_speedCombo->setCurrentIndex(3);
    connect(m_speedCombo, &QComboBox::activated, this,
        [this](int i) { setPlaybackSpeed(m_speedCombo->itemData(i).toDouble()); });
    bar->addWidget(m_speedCombo);
    for (QAction* t : { a->loop, a->follow, a->ghosts }) {
        bar->addAction(t);
        if (auto* button = qobject_cast<QToolButton*>(bar->widgetForAction(t)))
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

void MainWindow::buildStatusBar()
{
    m_progress = new QProgressBar;
    m_progress->setObjectName("jobProgress");
    m_progress->setRange(0, 0); // busy until the analysis reports a fraction
    m_progress->setMaximumWidth(200);
    m_progress->hide();
    m_cancelButton = new QToolButton;
    m_cancelButton->setObjectName("cancelJob");
    m_cancelButton->setText(tr("Cancel"));
    m_cancelButton->setToolTip(tr("Stop opening or analysing; the clip shown stays"));
    m_cancelButton->hide();
    connect(m_cancelButton, &QToolButton::clicked, this, &MainWindow::cancelJob);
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
    statusBar()->addPermanentWidget(m_cancelButton);
    // The background export's own progress and Cancel (it may run beside an analysis).
    m_exportProgress = new QProgressBar;
    m_exportProgress->setObjectName("exportProgress");
    m_exportProgress->setMaximumWidth(160);
    m_exportProgress->setFormat(tr("Export %v/%m"));
    m_exportProgress->hide();
    m_exportCancel = new QToolButton;
    m_exportCancel->setObjectName("cancelExport");
    m_exportCancel->setText(tr("Cancel Export"));
    m_exportCancel->setToolTip(tr("Stop exporting before the next picture"));
    m_exportCancel->hide();
    connect(m_exportCancel, &QToolButton::clicked, this, [this] { m_view->cancelExport(); });
    statusBar()->addPermanentWidget(m_exportProgress);
    statusBar()->addPermanentWidget(m_exportCancel);
    statusBar()->addPermanentWidget(m_frameLabel);
}

void MainWindow::connectView()
{
    ClipSession* session = m_view->session();
    AnnotationStore* store = m_view->annotations();
    PlaybackController* playback = m_view->playback();
    connect(m_view, &ClipView::clipReady, this, &MainWindow::onClipReady);
    connect(m_view, &ClipView::loadFailed, this, &MainWindow::loadFailed);
    connect(m_view, &ClipView::firstFrameDrawn, this, &MainWindow::firstFrameDrawn);
    connect(m_view, &ClipView::notice, this, &MainWindow::showMessage);
    connect(m_view, &ClipView::statusMessage, this,
        [this](const QString& text, int ms) { statusBar()->showMessage(text, ms); });

    connect(m_view, &ClipView::exportProgress, this, [this](int done, int total) {
        m_exportProgress->setRange(0, total);
        m_exportProgress->setValue(done);
    });
    connect(m_view, &ClipView::exportFinished, this,
        [this](const QStringList& files, const QString& error, bool cancelled) {
            m_exportProgress->hide();
            m_exportCancel->hide();
            const QString dir = QDir::toNativeSeparators(m_exportSettings.dir);
            if (cancelled) {
                statusBar()->showMessage(tr("Export cancelled (%n file(s) written)", nullptr,
                                             int(files.size())),
                    6000);
                return;
            }
            if (error.isEmpty()) {
                statusBar()->showMessage(
                    tr("Exported %1 file(s) to %2").arg(files.size()).arg(dir), 6000);
                return;
            }
            // Reported from the event loop, never from a command: the status bar keeps it and
            // a notice that does not block says it once (no modal dialog).
            m_lastMessage = tr("Export failed: %1").arg(error);
            statusBar()->showMessage(m_lastMessage);
            if (!m_interactive)
                return;
            if (!m_exportNotice) {
                m_exportNotice = new QMessageBox(QMessageBox::Warning, tr("Export failed"), {},
                    QMessageBox::Close, this);
                m_exportNotice->setObjectName("exportNotice");
                m_exportNotice->setModal(false);
                m_exportNotice->setWindowModality(Qt::NonModal);
                m_exportNotice->setAttribute(Qt::WA_DeleteOnClose);
            }
            m_exportNotice->setText(tr("The keyposes could not be exported to %1: %2")
                                        .arg(dir, error));
            m_exportNotice->show();
        });

    connect(session, &ClipSession::started, this, [this](const QString& what) {
        m_progress->setRange(0, 0);
        m_progress->show();
        m_cancelButton->show();
        statusBar()->showMessage(what);
    });
    connect(session, &ClipSession::progress, this, [this](double fraction, const QString& step) {
        if (fraction < 0) {
            m_progress->setRange(0, 0);
        } else {
            m_progress->setRange(0, 1000);
            m_progress->setValue(int(std::lround(fraction * 1000)));
        }
        m_progress->setFormat(step);
        m_progress->setToolTip(step);
    });
    connect(session, &ClipSession::finished, this, [this] {
        m_progress->hide();
        m_cancelButton->hide();
    });
    connect(session, &ClipSession::cancelled, this,
        [this] { statusBar()->showMessage(tr("Cancelled"), 3000); });
    connect(session, &ClipSession::opened, this, [this] {
        if (!clipPath().isEmpty())
            addRecentFile(clipPath());
        m_saveFailureShown = false;
        if (m_saveNotice)
            m_saveNotice->close();
    });

    connect(store, &AnnotationStore::saved, this, [this](AnnotationKind kind, const QString& at) {
        if (kind == AnnotationKind::Edits)
            emit editsSaved(at);
    });
    connect(store, &AnnotationStore::saveFailed, this,
        [this](AnnotationKind kind, const QString& error) {
            if (kind == AnnotationKind::Edits)
                onSaveFailed(error);
        });
    connect(store, &AnnotationStore::stateChanged, this, &MainWindow::updateTitle);
    connect(m_view->document(), &KeyposeDocument::editsChanged, this, [this] {
        updateClipInfo();
        updateTitle();
    });
    connect(playback, &PlaybackController::frameChanged, this, &MainWindow::updateFrameLabel);
    connect(playback, &PlaybackController::rateChanged, this, [this](double rate) {
        int best = 0;
        for (int i = 0; i < m_speedCombo->count(); ++i)
            if (std::fabs(m_speedCombo->itemData(i).toDouble() - rate)
                < std::fabs(m_speedCombo->itemData(best).toDouble() - rate))
                best = i;
        m_speedCombo->setCurrentIndex(best);
        updateFrameLabel();
    });
}

void MainWindow::restoreSettings()
{
    QSettings s;
    if (!restoreGeometry(s.value("window/geometry").toByteArray()))
        resize(1440, 940);
    restoreState(s.value("window/state").toByteArray());
    m_view->restoreLayout(s);
    // Parameters: stored as the same NAME=VALUE text the CLI takes.
    Params params;
    s.beginGroup("params");
    for (const QString& key : s.childKeys()) {
        try {
            params.set(key.toStdString(), s.value(key).toString().toStdString());
        } catch (const std::exception&) {
            // A value from an older version that no longer parses: keep the default.
        }
    }
    s.endGroup();
    try {
        params.validate();
    } catch (const std::exception&) {
        params = Params {};
    }
    m_view->session()->setParams(params); // nothing open yet: only stored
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
    m_view->saveLayout(s);
    s.remove("params");
    s.beginGroup("params");
    for (const auto& [name, value] : params().list())
        s.setValue(QString::fromStdString(name), QString::fromStdString(value));
    s.endGroup();
    s.setValue("export/dir", m_exportSettings.dir);
    s.setValue("export/size", m_exportSettings.size);
    s.setValue("export/transparent", m_exportSettings.transparent);
    s.setValue("export/sideView", m_exportSettings.sideView);
    s.setValue("export/sheet", m_exportSettings.sheet);
}

// ---------------------------------------------------------------------------------------------
// Forwarding to the parts

void MainWindow::openClip(const QString& path, const QString& asfPath)
{
    m_view->openClip(path, asfPath);
}

void MainWindow::openDemo()
{
    m_view->openDemo();
}
bool MainWindow::isBusy() const
{
    return m_view->session()->isBusy();
}
void MainWindow::cancelJob()
{
    m_view->session()->cancel();
}

void MainWindow::setInteractive(bool on)
{
    m_interactive = on;
    m_view->setInteractive(on);
}

const Clip* MainWindow::clip() const
{
    return m_view->document()->clip();
}
QString MainWindow::clipPath() const
{
    return m_view->session()->clipPath();
}
QString MainWindow::sidecarFile() const
{
    return m_view->annotations()->location(AnnotationKind::Edits);
}
int MainWindow::currentFrame() const
{
    return m_view->playback()->frame();
}
bool MainWindow::isPlaying() const
{
    return m_view->playback()->isPlaying();
}
bool MainWindow::hasUnsavedEdits() const
{
    return clip() && m_view->annotations()->hasUnsaved(AnnotationKind::Edits);
}
const Params& MainWindow::params() const
{
    return m_view->session()->params();
}

void MainWindow::setParams(const Params& params)
{
    m_view->session()->setParams(params);
    saveSettings();
}

void MainWindow::seekFrame(int frame)
{
    m_view->playback()->seekFrame(frame);
}
void MainWindow::seekTime(double seconds)
{
    m_view->playback()->seekTime(seconds);
}
void MainWindow::setPlaying(bool on)
{
    m_view->playback()->setPlaying(on);
}
void MainWindow::togglePlaying()
{
    m_view->playback()->togglePlaying();
}
void MainWindow::setPlaybackSpeed(double factor)
{
    m_view->playback()->setRate(factor);
}

QStringList MainWindow::exportKeyposes(const ExportSettings& settings)
{
    return m_view->exportKeyposes(settings);
}

void MainWindow::startExport(const ExportSettings& settings)
{
    m_exportSettings = settings;
    try {
        m_view->startExport(settings);
    } catch (const std::exception& e) {
        showMessage(tr("Export failed"), QString::fromStdString(e.what()), true);
        return;
    }
    if (!m_view->isExporting())
        return; // it ended at once (no threaded GL)
    m_exportProgress->setRange(0, int(document()->keyposes().size()));
    m_exportProgress->setValue(0);
    m_exportProgress->show();
    m_exportCancel->show();
    statusBar()->showMessage(tr("Exporting to %1…").arg(QDir::toNativeSeparators(settings.dir)));
}

bool MainWindow::isExporting() const
{
    return m_view->isExporting();
}

QImage MainWindow::snapshot()
{
    QImage image = grab().toImage();
    m_view->paintViewInto(image, this);
    return image;
}

void MainWindow::onClipReady()
{
    const Clip* c = clip();
    const Analysis* a = document()->analysis();
    const size_t warnings = c->warnings.size() + a->warnings.size();
    // The badge also shows when roles were guessed (stand-ins, by structure, generic mode).
    const bool guessed = clipHealthNeedsAttention(*a);
    m_warningsButton->setVisible(warnings > 0 || guessed);
    m_warningsButton->setText(warnings > 0 ? tr("%n warning(s)", nullptr, int(warnings))
                                           : tr("Roles guessed"));
    m_warningsButton->setToolTip(tr("Clip information: how Keypose read this clip (Ctrl+I)"));
    updateClipInfo();
    updateTitle();
    updateFrameLabel();
    emit clipReady();
}

// ---------------------------------------------------------------------------------------------
// Saving

void MainWindow::onSaveFailed(const QString& error)
{
    const QString where = QDir::toNativeSeparators(sidecarFile());
    const QString text = tr("Edits not saved: %1").arg(error);
    m_lastMessage = text;
    statusBar()->showMessage(text);
    updateTitle();
    // Said once per clip in a notice that does not block (never a dialog from a command); the
    // title's "*" and the status bar keep saying it. Each later edit retries.
    if (!m_interactive || m_saveFailureShown)
        return;
    m_saveFailureShown = true;
    if (!m_saveNotice) {
        m_saveNotice = new QMessageBox(
            QMessageBox::Warning, tr("Edits not saved"), {}, QMessageBox::Close, this);
        m_saveNotice->setObjectName("saveNotice");
        m_saveNotice->setModal(false);
        m_saveNotice->setWindowModality(Qt::NonModal);
        QPushButton* retry = m_saveNotice->addButton(tr("&Retry"), QMessageBox::AcceptRole);
        QPushButton* saveAs = m_saveNotice->addButton(tr("Save &As…"), QMessageBox::ActionRole);
        // Clicks close the box first; the actions run from the event loop afterwards.
        connect(retry, &QPushButton::clicked, this, [this] {
            QMetaObject::invokeMethod(this, &MainWindow::saveEdits, Qt::QueuedConnection);
        });
        connect(saveAs, &QPushButton::clicked, this, [this] {
            QMetaObject::invokeMethod(this, &MainWindow::saveEditsAs, Qt::QueuedConnection);
        });
    }
    m_saveNotice->setText(tr("Your keypose edits could not be saved to %1: %2.\n\nThey are kept "
                             "in memory while the clip is open, and saving is tried again after "
                             "each edit.")
                              .arg(where, error));
    m_saveNotice->show();
}

bool MainWindow::saveEdits()
{
    if (!clip())
        return false;
    if (clipPath().isEmpty())
        return saveEditsAs();
    return m_view->annotations()->save(AnnotationKind::Edits);
}

bool MainWindow::saveEditsAs()
{
    if (!clip())
        return false;
    const QString start
        = clipPath().isEmpty() ? QDir::homePath() + "/demo.keypose.json" : sidecarFile();
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Save Edits As"), start, tr("Keypose edits (*.json)"));
    if (path.isEmpty())
        return false;
    try {
        m_view->annotations()->saveCopy(path);
    } catch (const std::exception& e) {
        showMessage(tr("Edits not saved"), tr("Could not write %1: %2").arg(path, e.what()), true);
        return false;
    }
    statusBar()->showMessage(tr("Edits saved to %1").arg(path), 5000);
    updateTitle();
    return true;
}

// ---------------------------------------------------------------------------------------------
// Dialogs

void MainWindow::showExportDialog()
{
    if (!clip())
        return;
    ExportSettings initial = m_exportSettings;
    const QString path = clipPath();
    if (initial.dir.isEmpty())
        initial.dir = path.isEmpty() ? QDir::homePath() + "/keyposes"
                                     : QFileInfo(path).absolutePath() + "/"
                + QFileInfo(path).completeBaseName() + "_keyposes";
    ExportDialog dialog(initial, int(document()->keyposes().size()), m_view->hasRenderer(), this);
    if (dialog.exec() != QDialog::Accepted)
        return;
    startExport(dialog.settings());
    saveSettings();
}

void MainWindow::showSettingsDialog()
{
    SettingsDialog dialog(params(), this);
    if (dialog.exec() == QDialog::Accepted)
        setParams(dialog.params());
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
    const Analysis* a = document()->analysis();
    const Clip* c = clip();
    if (!c || !a)
        return;
    const QString path = clipPath();
    ClipFacts facts;
    facts.append({tr("File"), path.isEmpty() ? tr("generated") : path});
    if (!m_view->session()->asfPath().isEmpty())
        facts.append({tr("Skeleton file"), m_view->session()->asfPath()});
    facts.append({tr("Frames"), tr("%1 at %2 fps (%3 s), analysed %4–%5")
                                    .arg(a->frames)
                                    .arg(a->fps)
                                    .arg((a->frames - 1) / a->fps, 0, 'f', 2)
                                    .arg(a->firstFrame)
                                    .arg(a->lastFrame)});
    facts.append({tr("Joints"), QString::number(c->skeleton.jointCount())});
    facts.append(clipFileFacts(*c)); // what the reader found (FBX: takes, unit, up axis)
    facts.append({tr("Keyposes"), tr("%1 automatic of %2 candidates (%3 clusters), %4 after edits")
                                      .arg(a->keyposes.size())
                                      .arg(a->candidates.size())
                                      .arg(a->clustering.count)
                                      .arg(document()->keyposes().size())});
    facts.append({tr("Edits file"),
                  path.isEmpty() ? tr("none (generated clip)")
                                 : sidecarFile() + (m_view->annotations()->isFallback(AnnotationKind::Edits)
                                                        ? tr(" (per-user: the clip's folder is read-only)")
                                                        : QString())});
    // The dialog is closed before the mapping is stored and the clip re-analysed: nothing is
    // saved behind a modal dialog.
    showClipHealth(
        this, *c, *a,
        [this](const RoleMapping& mapping) { applyRoleMapping(mapping); }, facts);
}

void MainWindow::applyRoleMapping(const RoleMapping& mapping)
{
    const Clip* c = clip();
    if (!c)
        return;
    try {
        m_mappings->remember(skeletonSignature(c->skeleton), mapping);
    } catch (const std::exception& e) {
        showMessage(tr("Role mapping not saved"),
                    tr("The mapping applies to this clip only: %1").arg(QString::fromUtf8(e.what())),
                    true);
    }
    // The session looks the mapping up for every clip of this skeleton, this one included.
    m_view->session()->reanalyse();
}

// ---------------------------------------------------------------------------------------------
// Chrome

void MainWindow::updateTitle()
{
    const Clip* c = clip();
    QString name = c ? QString::fromStdString(c->name()) : tr("No clip");
    if (c && clipPath().isEmpty())
        name = tr("Demo walk (generated)");
    // "[*]" is where Qt puts the unsaved mark.
    setWindowTitle(name + QStringLiteral("[*] — Keypose"));
    setWindowModified(hasUnsavedEdits());
    ClipActions* a = m_view->clipActions();
    for (QAction* x : { a->save, a->saveAs, a->exportKeyposes })
        x->setEnabled(c != nullptr);
}

void MainWindow::updateClipInfo()
{
    const Analysis* a = document()->analysis();
    if (!clip() || !a) {
        m_clipInfo->setText(tr("no clip"));
        return;
    }
    const QString name
        = clipPath().isEmpty() ? tr("demo walk") : QString::fromStdString(clip()->name());
    m_clipInfo->setText(tr("%1 · %2 fps · %3 fr · %4 kp")
                            .arg(name)
                            .arg(a->fps, 0, 'g', 4)
                            .arg(a->frames)
                            .arg(document()->keyposes().size()));
    m_clipInfo->setToolTip(tr("%1 candidates, %2 clusters; analysed in %3 ms")
                               .arg(a->candidates.size())
                               .arg(a->clustering.count)
                               .arg(a->timings.total, 0, 'f', 0));
}

void MainWindow::updateFrameLabel()
{
    const Analysis* a = document()->analysis();
    if (!clip() || !a) {
        m_frameLabel->clear();
        return;
    }
    const int frame = currentFrame();
    m_frameLabel->setText(tr("frame %1 / %2 · %3 s · %4×")
                              .arg(frame)
                              .arg(a->frames - 1)
                              .arg(a->timeOf(frame), 0, 'f', 3)
                              .arg(m_view->playback()->rate()));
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
            QStringLiteral("&%1 %2").arg(n % 10).arg(QFileInfo(path).fileName()), this,
            [this, path] { openClip(path); });
        a->setToolTip(path);
        a->setStatusTip(path);
        a->setData(path);
        a->setEnabled(QFileInfo::exists(path));
    }
    // Libraries next to files; the key is the one the library window writes.
    const QStringList libraries =
        m_openFolder ? QSettings().value("library/recent").toStringList() : QStringList();
    if (!libraries.isEmpty())
        m_recentMenu->addSection(tr("Libraries"));
    for (const QString& dir : libraries) {
        QAction* a = m_recentMenu->addAction(QDir::toNativeSeparators(dir), this,
                                             [this, dir] { m_openFolder(dir); });
        a->setData(dir);
        a->setEnabled(QFileInfo(dir).isDir());
    }
    if (recent.isEmpty() && libraries.isEmpty())
        m_recentMenu->addAction(tr("(none)"))->setEnabled(false);
    m_recentMenu->addSeparator();
    m_recentMenu->addAction(tr("&Clear List"), this, [this] {
        QSettings().remove("recentFiles");
        updateRecentMenu();
    });
}

bool MainWindow::mergeOutsideChanges()
{
    const AnnotationStore::Merged merged = m_view->annotations()->mergeOutside();
    const std::set<int>& frames = merged.frames;
    const bool truth = merged.truth;
    if (!frames.empty() || truth)
        statusBar()->showMessage(tr("Changes made outside this window were merged"), 8000);
    return !frames.empty() || truth;
}

void MainWindow::changeEvent(QEvent* event)
{
    QMainWindow::changeEvent(event);
    if (event->type() == QEvent::ActivationChange && isActiveWindow())
        mergeOutsideChanges();
}

void MainWindow::closeEvent(QCloseEvent* event)
{
    if (!m_view->confirmDiscardEdits()) {
        event->ignore();
        return;
    }
    // A running analysis stops at its next step; ~ClipSession waits for it. So does an export,
    // at its next picture (waited for here: nothing is written once the window is closed).
    m_view->session()->cancel();
    m_view->stopExport();
    saveSettings();
    event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event)
{
    if (event->mimeData()->hasUrls())
        for (const QUrl& url : event->mimeData()->urls())
            if (url.isLocalFile() && (isClipFile(url.toLocalFile()) ||
                                      (m_openFolder && QFileInfo(url.toLocalFile()).isDir()))) {
                event->acceptProposedAction();
                return;
            }
}

void MainWindow::dropEvent(QDropEvent* event)
{
    for (const QUrl& url : event->mimeData()->urls()) {
        if (url.isLocalFile() && m_openFolder && QFileInfo(url.toLocalFile()).isDir()) {
            event->acceptProposedAction();
            m_openFolder(url.toLocalFile());
            return;
        }
        if (url.isLocalFile() && isClipFile(url.toLocalFile())) {
            event->acceptProposedAction();
            openClip(url.toLocalFile());
            return;
        }
    }
}

void MainWindow::setFolderOpener(std::function<void(const QString&)> opener)
{
    m_openFolder = std::move(opener);
    m_openFolderAction->setVisible(m_openFolder != nullptr);
    updateRecentMenu();
}

} // namespace keypose::ui
