#include "ui/main_window.h"

#include "core/formats/reader_registry.h"
#include "core/keypose/analysis.h"
#include "core/kinematics/role_mapping_store.h"
#include "ui/dialogs/help_menu.h"
#include "ui/dialogs/settings_dialog.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_session.h"
#include "ui/session/annotation_store.h"
#include "ui/session/clip_shell.h"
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
#include <set>

// Resources of a static library must be registered by hand (outside any namespace).
static void initKeyposeResources()
{
    Q_INIT_RESOURCE(keypose);
}

namespace keypose::ui {

namespace {

constexpr int kMaxRecent = 10;

// A file some reader of the registry reads (core/formats/reader_registry).
bool isClipFile(const QString& path)
{
    return readerForFile(QFileInfo(path).fileName().toStdString()) != nullptr;
}

// "Motion clips (*.bvh …);;BVH (*.bvh);;…;;All files (*)": one entry per reader, in the
// registry's order.
QString openFilter()
{
    QStringList entries { QObject::tr("Motion clips (%1)")
                              .arg(QString::fromStdString(clipFilePatterns())) };
    for (const ClipReader& reader : clipReaders()) {
        QStringList patterns;
        for (const std::string& ext : reader.extensions)
            patterns << "*" + QString::fromStdString(ext);
        entries << QStringLiteral("%1 (%2)").arg(QString::fromUtf8(reader.label),
            patterns.join(' '));
    }
    entries << QObject::tr("All files (*)");
    return entries.join(QStringLiteral(";;"));
}

} // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent)
    , m_doc(new ClipDocument(this))
    , m_view(new ClipView(m_doc, this))
    , m_shell(new ClipShell(this, m_doc, m_view))
{
    initKeyposeResources();
    setWindowIcon(QIcon(QStringLiteral(":/keypose/keypose.svg")));
    setAcceptDrops(true);
    setCentralWidget(m_view);
    // Role mappings set in Clip ▸ Info, remembered per skeleton in the per-user data folder.
    m_mappings = std::make_shared<RoleMappingStore>(
        QStandardPaths::writableLocation(QStandardPaths::AppDataLocation).toStdString());
    m_doc->session()->setMappingStore(m_mappings);
    m_shell->setRoleMappingHandler(
        [this](const ClipShell::RoleMapping& m) { applyRoleMapping(m); });

    buildActions();
    buildMenus();
    buildToolBar();
    connectView();

    m_defaultLayout = saveState();
    restoreSettings();
    updateTitle();
}

MainWindow::~MainWindow()
{
    saveSettings();
    // The view and the shell go before the document they borrow.
    delete m_shell;
    delete m_view;
    m_doc->document()->disconnect(this);
    m_doc->session()->disconnect(this);
    m_doc->annotations()->disconnect(this);
    m_doc->disconnect(this);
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
    QStringList formats; // the reader registry's, as the open dialog lists them
    for (const ClipReader& r : clipReaders())
        formats << QString::fromLatin1(r.label);
    m_openAction->setToolTip(tr("Open a clip: %1 (Ctrl+O)").arg(formats.join(QStringLiteral(", "))));
    connect(m_openAction, &QAction::triggered, this, [this] {
        QSettings settings;
        const QString path = QFileDialog::getOpenFileName(this, tr("Open Motion Clip"),
            settings.value("lastDir").toString(), openFilter());
        if (!path.isEmpty()) {
            settings.setValue("lastDir", QFileInfo(path).absolutePath());
            openClip(path);
        }
    });
    m_demoAction = make("Demo", tr("Open &Demo Clip"), none);
    connect(m_demoAction, &QAction::triggered, m_doc, &ClipDocument::openDemo);
    m_quitAction = make("Quit", tr("&Quit"), none);
    m_quitAction->setShortcut(QKeySequence::Quit);
    m_quitAction->setMenuRole(QAction::QuitRole);
    connect(m_quitAction, &QAction::triggered, this, &QWidget::close);
    addActions({ m_openAction, m_demoAction, m_quitAction });

    ClipActions* a = m_view->clipActions();
    connect(a->settings, &QAction::triggered, this, &MainWindow::showSettingsDialog);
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
    m_shell->fillFileMenu(file);
    file->addSeparator();
    file->addAction(m_quitAction);
    updateRecentMenu();
    m_view->clipActions()->fillMenuBar(menuBar(), m_view->filteredCurvesMenu());
    addHelpMenu(this);  // shared with the library window (issue 17)
}

void MainWindow::buildToolBar()
{
    QToolBar* bar = addToolBar(tr("Main"));
    bar->setObjectName("mainToolBar");
    bar->setMovable(false);
    bar->setIconSize(QSize(20, 20));
    bar->addAction(m_openAction);
    bar->addSeparator();
    m_shell->fillToolBar(bar);
}

void MainWindow::connectView()
{
    connect(m_doc, &ClipDocument::clipReady, this, [this] {
        updateTitle();
        emit clipReady();
    });
    connect(m_doc, &ClipDocument::loadFailed, this, &MainWindow::loadFailed);
    connect(m_view, &ClipView::firstFrameDrawn, this, &MainWindow::firstFrameDrawn);
    connect(m_doc->annotations(), &AnnotationStore::saved, this,
        [this](AnnotationKind kind, const QString& at) {
            if (kind == AnnotationKind::Edits)
                emit editsSaved(at);
        });
    connect(m_doc, &ClipDocument::notice, this, &MainWindow::showMessage);
    connect(m_doc, &ClipDocument::statusMessage, this,
        [this](const QString& text, int ms) { statusBar()->showMessage(text, ms); });
    connect(m_doc->session(), &ClipSession::opened, this, [this] {
        if (!m_doc->session()->clipPath().isEmpty())
            addRecentFile(m_doc->session()->clipPath());
    });
    connect(m_shell, &ClipShell::titleChanged, this, &MainWindow::updateTitle);
    connect(m_shell, &ClipShell::exportSettingsChanged, this, &MainWindow::saveSettings);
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
    m_doc->session()->setParams(params); // nothing open yet: only stored
    m_shell->restoreSettings(s);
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
    m_shell->saveSettings(s);
}

// ---------------------------------------------------------------------------------------------
// The document

void MainWindow::openClip(const QString& path, const QString& asfPath)
{
    m_doc->openClip(path, asfPath);
}

void MainWindow::setInteractive(bool on)
{
    m_doc->setInteractive(on);
    m_shell->setInteractive(on);
}

QString MainWindow::lastMessage() const
{
    return m_shell->lastMessage();
}

const Params& MainWindow::params() const
{
    return m_doc->session()->params();
}

void MainWindow::setParams(const Params& params)
{
    m_doc->session()->setParams(params);
    saveSettings();
}

QImage MainWindow::snapshot()
{
    QImage image = grab().toImage();
    m_view->paintViewInto(image, this);
    return image;
}

// ---------------------------------------------------------------------------------------------
// Dialogs

void MainWindow::showSettingsDialog()
{
    SettingsDialog dialog(params(), this);
    if (dialog.exec() == QDialog::Accepted)
        setParams(dialog.params());
}

void MainWindow::showMessage(const QString& title, const QString& text, bool error)
{
    m_shell->showMessage(title, text, error);
}

void MainWindow::applyRoleMapping(const std::map<std::string, std::string>& mapping)
{
    const Clip* c = m_doc->document()->clip();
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
    m_doc->session()->reanalyse();
}

// ---------------------------------------------------------------------------------------------
// Chrome

void MainWindow::updateTitle()
{
    // "[*]" is where Qt puts the unsaved mark.
    setWindowTitle(m_shell->clipTitle() + QStringLiteral("[*] — Keypose"));
    setWindowModified(m_shell->hasUnsavedEdits());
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
    const AnnotationStore::Merged merged = m_doc->annotations()->mergeOutside();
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
    if (!m_doc->confirmDiscardEdits()) {
        event->ignore();
        return;
    }
    // A running analysis stops at its next step; ~ClipSession waits for it. So does an export,
    // at its next picture (waited for here: nothing is written once the window is closed).
    m_doc->session()->cancel();
    m_doc->stopExport();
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
