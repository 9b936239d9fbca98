// The library window's Clip ▸ Notes… (issue 17): the open clip's note in a NotesEditor, stored
// in library.db by one Library::setNote when Save is pressed; another writer's note merged by
// checkOutsideChanges (mergeOutsideNote). docs/library_ui.md, "Notes". And View ▸ Hover: Step
// Keyposes / Play Motion (HoverPlayer, "Hover playback").
#include "ui/library/hover_player.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/library/notes_editor.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_view.h"

#include <QAction>
#include <QActionGroup>
#include <QMenu>
#include <QSettings>
#include <QStatusBar>

namespace keypose::ui {

void LibraryWindow::buildNotes()
{
    QAction* notes = m_clipView->clipActions()->notes;
    notes->setEnabled(true);
    notes->setToolTip(tr("The clip's note, kept in the library (Ctrl+Shift+N)"));
    notes->setStatusTip(notes->toolTip());
    connect(notes, &QAction::triggered, this, &LibraryWindow::editNotes);
}

NotesEditor* LibraryWindow::notesEditor()
{
    if (!m_notes) {
        m_notes = new NotesEditor(
            [this](qint64 clip, const QString& note) -> QString {
                if (!m_lib)
                    return tr("no library is open");
                try {
                    m_lib->setNote(clip, note.toStdString()); // one transaction
                } catch (const std::exception& e) {
                    return QString::fromUtf8(e.what());
                }
                refreshRows({clip}); // the tile's and the Notes filter's row
                return {};
            },
            this);
        m_notes->setInteractive(m_interactive);
        connect(m_notes, &NotesEditor::saved, this, [this](qint64 clip) {
            const library::ClipRow* row = m_model->clipById(clip);
            statusBar()->showMessage(
                tr("Note of %1 saved").arg(row ? QString::fromStdString(row->relPath) : QString()),
                5000);
        });
    }
    return m_notes;
}

void LibraryWindow::editNotes()
{
    if (!m_lib || m_currentClip < 0)
        return;
    NotesEditor* notes = notesEditor();
    if (notes->clip() != m_currentClip || !notes->isVisible()) {
        if (!notes->confirmLeave())
            return;
        std::optional<library::ClipRow> row;
        try {
            row = m_lib->clip(m_currentClip); // the note as stored now, not as the tile has it
        } catch (const std::exception& e) {
            statusBar()->showMessage(
                tr("The note could not be read: %1").arg(QString::fromUtf8(e.what())), 10000);
            return;
        }
        if (!row)
            return;
        notes->edit(m_currentClip, QString::fromStdString(row->relPath),
            QString::fromStdString(row->note));
    }
    notes->show();
    notes->raise();
    notes->activateWindow();
}

bool LibraryWindow::leaveNotes(qint64 next)
{
    if (!m_notes || !m_notes->isVisible() || m_notes->clip() == next)
        return true;
    if (!m_notes->confirmLeave())
        return false;
    if (next < 0)
        m_notes->hide(); // Back, closing; another clip: openClip shows that clip's note
    return true;
}

void LibraryWindow::mergeOutsideNote()
{
    if (!m_notes || !m_notes->isVisible() || !m_lib)
        return;
    try {
        if (const auto row = m_lib->clip(m_notes->clip()))
            m_notes->mergeOutside(QString::fromStdString(row->note));
    } catch (const std::exception&) { // busy: the next change of the stamp asks again
    }
}

namespace {
const char* const kHoverPlaysKey = "library/hoverPlays";
}

void LibraryWindow::buildHoverMenu(QMenu* view)
{
    m_hoverPlayer = new HoverPlayer(this);
    m_grid->setHoverPlayer(m_hoverPlayer, [this](qint64 id) -> QString {
        const library::ClipRow* row = m_model->clipById(id);
        return row && m_lib ? QString::fromStdString(m_lib->absolutePath(*row)) : QString();
    });
    view->addSeparator();
    auto* group = new QActionGroup(this);
    QAction* step = view->addAction(tr("Hover: Step &Keyposes"));
    step->setObjectName(QStringLiteral("actionHoverSteps"));
    step->setToolTip(tr("Moving across a tile steps through its keyposes"));
    m_hoverPlayAction = view->addAction(tr("Hover: &Play Motion"));
    m_hoverPlayAction->setObjectName(QStringLiteral("actionHoverPlays"));
    m_hoverPlayAction->setToolTip(tr("A tile under the pointer plays its clip at real speed"));
    for (QAction* a : {step, m_hoverPlayAction}) {
        a->setCheckable(true);
        group->addAction(a);
    }
    const bool plays = QSettings().value(QLatin1String(kHoverPlaysKey), false).toBool();
    (plays ? m_hoverPlayAction : step)->setChecked(true);
    m_grid->setHoverPlays(plays);
    connect(m_hoverPlayAction, &QAction::toggled, this, &LibraryWindow::setHoverPlays);
}

void LibraryWindow::setHoverPlays(bool plays)
{
    if (m_hoverPlayAction->isChecked() != plays) {
        const auto step = findChild<QAction*>(QStringLiteral("actionHoverSteps"));
        (plays ? m_hoverPlayAction : step)->setChecked(true); // toggled() comes back here
        return;
    }
    QSettings().setValue(QLatin1String(kHoverPlaysKey), plays);
    m_grid->setHoverPlays(plays);
}

} // namespace keypose::ui
