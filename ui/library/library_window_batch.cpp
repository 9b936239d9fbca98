// The library window's batch actions on the selection (issue 17): the Selection menu, the
// status bar's progress and Cancel, the summary at the end. The work is BatchRunner's.
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/dialogs/settings_dialog.h"

#include <QApplication>
#include <QClipboard>
#include <QDesktopServices>
#include <QFileDialog>
#include <QMenu>
#include <QMenuBar>
#include <QStatusBar>
#include <QTableView>

namespace keypose::ui {

void LibraryWindow::buildBatch()
{
    m_batch = new BatchRunner(this);
    m_batchProgress = new BatchProgressWidget(this);
    m_batchProgress->hide();
    statusBar()->addPermanentWidget(m_batchProgress, 1);
    connect(m_batchProgress, &BatchProgressWidget::cancelRequested, m_batch, &BatchRunner::cancel);
    connect(m_batch, &BatchRunner::progress, this, [this](int done, int total, const QString& c) {
        m_batchProgress->setProgress(m_batch->lastReport().kind, done, total, c);
    });
    connect(m_batch, &BatchRunner::finished, this, &LibraryWindow::onBatchFinished);
    connect(m_grid->selectionModel(), &QItemSelectionModel::selectionChanged, this,
        &LibraryWindow::updateCounts);
    // The Selection menu acts on the selection as it is when an entry is picked.
    QMenu* menu = menuBar()->addMenu(tr("&Selection"));
    menu->setObjectName(QStringLiteral("menuSelection"));
    // Built now (the Help menu lists its keys) and again as it opens (the count in its texts).
    auto fill = [this, menu] {
        menu->clear();
        QAction* all = menu->addAction(tr("Select &All"), this,
            [this] { isGridMode() ? m_grid->selectAll() : m_table->selectAll(); });
        all->setShortcut(QKeySequence::SelectAll); // shown; the views handle the key themselves
        all->setShortcutContext(Qt::WidgetShortcut);
        menu->addSeparator();
        BatchActions a;
        a.run = [this](BatchKind k) { chooseBatchFolder(k); };
        a.copyPaths = [this] { copyClipPaths(); };
        a.reveal = [this] { revealClips(); };
        a.reanalyse = [this] { chooseReanalyseParams(); };
        addBatchMenu(*menu, int(selectedClips().size()), a);
    };
    fill();
    connect(menu, &QMenu::aboutToShow, this, fill);
}

std::vector<library::ClipRow> LibraryWindow::rowsOf(const std::vector<qint64>& clips) const
{
    std::vector<library::ClipRow> rows;
    for (qint64 id : clips)
        if (const library::ClipRow* row = m_model->clipById(id))
            rows.push_back(*row); // the keyposes as the tiles show them
    return rows;
}

bool LibraryWindow::startBatch(BatchKind kind, const QString& folder, std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    if (!m_lib || folder.isEmpty())
        return false;
    BatchOptions options;
    options.kind = kind;
    options.folder = folder;
    if (!m_batch->start(m_lib->location(), rowsOf(clips), options))
        return false;
    m_batchProgress->setProgress(kind, 0, int(clips.size()), {});
    m_batchProgress->show();
    return true;
}

void LibraryWindow::chooseBatchFolder(BatchKind kind, std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    if (clips.empty() || !m_interactive || m_batch->isRunning())
        return;
    const QString folder = QFileDialog::getExistingDirectory(this, tr("Export into Folder"));
    if (!folder.isEmpty())
        startBatch(kind, folder, clips);
}

void LibraryWindow::onBatchFinished()
{
    m_batchProgress->hide();
    const BatchReport& r = m_batch->lastReport();
    statusBar()->showMessage(r.summary(), 30000);
    if (!r.failures.isEmpty() || !r.error.isEmpty())
        showMessage(tr("Batch export"), r.summary());
    else
        m_lastMessage = r.summary();
}

QString LibraryWindow::copyClipPaths(std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    if (!m_lib || clips.empty())
        return {};
    const QString text = clipPathsText(*m_lib, rowsOf(clips));
    QApplication::clipboard()->setText(text);
    statusBar()->showMessage(
        clips.size() == 1 ? tr("1 path copied") : tr("%1 paths copied").arg(clips.size()), 5000);
    return text;
}

QList<QUrl> LibraryWindow::revealClips(std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    if (!m_lib || clips.empty())
        return {};
    const QList<QUrl> urls = revealUrls(*m_lib, rowsOf(clips));
    if (m_interactive)
        for (const QUrl& url : urls)
            QDesktopServices::openUrl(url);
    return urls;
}

void LibraryWindow::chooseReanalyseParams(std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    if (!m_lib || clips.empty())
        return;
    // The dialog opens once, on the first clip's parameters; what the person changes there is
    // stored for every clip (each keeps its other overrides).
    Params base;
    try {
        base = m_lib->clipParams(clips.front());
    } catch (const std::exception& e) {
        statusBar()->showMessage(tr("The parameters could not be read: %1")
                                     .arg(QString::fromUtf8(e.what())), 10000);
        return;
    }
    SettingsDialog dialog(base, this);
    dialog.setWindowTitle(clips.size() == 1 ? tr("Re-analyse 1 Clip with Parameters")
                                            : tr("Re-analyse %1 Clips with Parameters")
                                                  .arg(clips.size()));
    if (dialog.exec() != QDialog::Accepted)
        return;
    const auto changes = paramChanges(base, dialog.params());
    if (changes.empty()) {
        statusBar()->showMessage(tr("No parameter changed: nothing re-analysed"), 8000);
        return;
    }
    reanalyseClips(changes, clips); // after the dialog has closed
}

int LibraryWindow::reanalyseClips(
    const std::vector<std::pair<std::string, std::string>>& changes, std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    if (!m_lib || clips.empty() || changes.empty())
        return 0;
    int stored = 0;
    QStringList failures;
    for (qint64 id : clips) {
        try {
            m_lib->settings().changeClipParams(id, changes); // one transaction per clip
            ++stored;
        } catch (const std::exception& e) {
            const library::ClipRow* row = m_model->clipById(id);
            failures << QStringLiteral("%1: %2").arg(
                row ? QString::fromStdString(row->relPath) : QString::number(id),
                QString::fromUtf8(e.what()));
        }
    }
    QStringList names;
    for (const auto& [name, value] : changes)
        names << QStringLiteral("%1=%2").arg(QString::fromStdString(name),
                                             QString::fromStdString(value));
    if (!failures.isEmpty())
        showMessage(tr("Re-analyse with parameters"),
            tr("%1 of %2 clips not changed: %3").arg(failures.size()).arg(clips.size())
                .arg(failures.join(QStringLiteral("; "))));
    if (stored > 0) {
        // Their stored results no longer match their inputs: the indexer re-analyses exactly
        // them (and anything else stale), in the background with the progress strip's Cancel;
        // the tiles follow as each clip is done.
        startIndexing();
        statusBar()->showMessage(tr("%1 stored for %2 clips; re-analysing")
                                     .arg(names.join(QStringLiteral(", "))).arg(stored), 10000);
    }
    return stored;
}

} // namespace keypose::ui
