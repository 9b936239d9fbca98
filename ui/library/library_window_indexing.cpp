// The library window's indexing in the background: workers hand progress and finished rows over
// under a mutex, a timer drains them into the model; Rescan (F5), Cancel, and a file watcher that
// rescans when the folders change. docs/library_ui.md.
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

}  // namespace keypose::ui
