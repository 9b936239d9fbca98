// The library window's clip page (issue 15, "one window shell"): the library's ClipDocument,
// the ClipView that draws it and the ClipShell around it (the standalone clip window's toolbar
// controls, status indicators and dialogs from one ClipActions), plus the library's own —
// Back, Previous / Next Clip, Find Similar Poses; opening a clip with the library's parameters
// and cached analysis, the tile following its edits, pose search. docs/library_ui.md.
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
    layout->addWidget(bar);

    // The clip document and its view; its edits and truth go to the library database through
    // the clip home set when a library opens (AnnotationStore saves from a queued slot, never
    // inside an undo command).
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
    {
        QSettings settings; // the export dialog's last choices, shared with the clip window
        m_clipShell->restoreSettings(settings);
    }
    connect(m_clipShell, &ClipShell::exportSettingsChanged, this, [this] {
        QSettings settings;
        m_clipShell->saveSettings(settings);
    });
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
    connect(m_clipDoc, &ClipDocument::clipReady, this, &LibraryWindow::onClipReady);
    connect(m_clipDoc->document(), &KeyposeDocument::editsChanged, this,
            &LibraryWindow::onEditsChanged);
    connect(m_clipDoc->annotations(), &AnnotationStore::saved, this,
        [this](AnnotationKind kind, const QString&) {
            if (kind == AnnotationKind::Edits)
                onEditsSaved();
        });
    connect(m_clipDoc->annotations(), &AnnotationStore::saveFailed, this,
        [this](AnnotationKind kind, const QString& error) {
            if (kind == AnnotationKind::Edits)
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
        stored = [home = std::make_shared<library::LibraryHome>(m_lib),
                     ref = ClipRef(m_currentPath.toStdString(), clip),
                     params]() -> std::shared_ptr<const Analysis> {
            // Only for the file the row describes and these parameters (LibraryHome): one
            // changed since it was indexed is analysed.
            if (std::optional<Analysis> a = home->cachedAnalysis(ref, params))
                return std::make_shared<const Analysis>(std::move(*a));
            return nullptr;
        };
    m_clipDoc->openClip(m_currentPath, params, std::move(stored), clip);
}

bool LibraryWindow::showsCurrentClip() const
{
    return m_currentClip >= 0 && m_lib
        && QFileInfo(m_clipDoc->annotations()->clipPath()) == QFileInfo(m_currentPath);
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
    // The edits came from the library database (LibraryHome) with the clip.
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
        matches = m_lib->poses().similar(clip, frame, options);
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

}  // namespace keypose::ui
