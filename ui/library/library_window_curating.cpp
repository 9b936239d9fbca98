// The library window's curating (issue 17): ratings, colour labels and tags on the selected clips,
// each stored in one transaction, the tiles following at once. docs/library_ui.md, "Curating".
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
    curate(clips,
        [&](const std::vector<std::int64_t>& ids) { m_lib->curating().setRating(ids, stars); });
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
    curate(clips,
        [&](const std::vector<std::int64_t>& ids) { m_lib->curating().setLabel(ids, set); });
}

void LibraryWindow::changeTags(const QStringList& add, const QStringList& remove,
                               std::vector<qint64> clips)
{
    if (clips.empty())
        clips = selectedClips();
    curate(clips, [&](const std::vector<std::int64_t>& ids) {
        for (const QString& t : add)
            m_lib->curating().addTag(ids, t.toStdString());
        for (const QString& t : remove)
            m_lib->curating().removeTag(ids, t.toStdString());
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

}  // namespace keypose::ui
