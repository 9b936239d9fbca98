// The library window's batch actions on the selection (issue 17): the Selection menu, the
// status bar's progress and Cancel, the summary at the end. The work is BatchRunner's.
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"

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

} // namespace keypose::ui
