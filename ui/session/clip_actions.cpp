#include "ui/session/clip_actions.h"

#include <QAction>
#include <QKeySequence>
#include <QMenu>
#include <QMenuBar>
#include <QStyle>
#include <QToolBar>
#include <QToolButton>
#include <QUndoStack>
#include <QWidget>

namespace keypose::ui {

QString ClipActions::notesOffTip()
{
    return tr("Notes are kept by a library: open the clip's folder with File ▸ Open Folder… to "
              "write one (Ctrl+Shift+N)");
}

ClipActions::ClipActions(QWidget* owner, QUndoStack* undoStack)
    : QObject(owner)
{
    const auto none = QStyle::StandardPixmap(-1);
    auto make = [owner](const char* name, const QString& text, QStyle::StandardPixmap icon,
                    QList<QKeySequence> keys, const QString& tip = {}) {
        auto* a = new QAction(text, owner);
        a->setObjectName(QStringLiteral("action") + QLatin1String(name));
        if (icon != QStyle::StandardPixmap(-1))
            a->setIcon(owner->style()->standardIcon(icon));
        a->setShortcuts(keys);
        if (!tip.isEmpty())
            a->setToolTip(tip);
        return a;
    };
    save = make("Save", tr("&Save Edits"), QStyle::SP_DialogSaveButton, { QKeySequence::Save });
    saveAs = make("SaveAs", tr("Save Edits &As…"), none, { QKeySequence::SaveAs });
    exportKeyposes
        = make("Export", tr("&Export Keyposes…"), none, { QKeySequence(Qt::CTRL | Qt::Key_E) });

    undo = undoStack->createUndoAction(owner, tr("&Undo"));
    undo->setObjectName("actionUndo");
    undo->setShortcut(QKeySequence::Undo);
    redo = undoStack->createRedoAction(owner, tr("&Redo"));
    redo->setObjectName("actionRedo");
    redo->setShortcuts(
        { QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y) });
    // Short fixed text on toolbars, the command in the tooltip: a toolbar button carrying the
    // command's text jumped with each edit (issue 15). Menus keep "Undo Add Keypose …".
    undo->setIconText(tr("Undo"));
    redo->setIconText(tr("Redo"));
    auto tip = [](QAction* action, const QString& verb, const QString& command) {
        action->setToolTip(command.isEmpty() ? verb : tr("%1 %2").arg(verb, command));
    };
    tip(undo, tr("Undo"), undoStack->undoText());
    tip(redo, tr("Redo"), undoStack->redoText());
    connect(undoStack, &QUndoStack::undoTextChanged, undo,
        [a = undo, tip](const QString& text) { tip(a, tr("Undo"), text); });
    connect(undoStack, &QUndoStack::redoTextChanged, redo,
        [a = redo, tip](const QString& text) { tip(a, tr("Redo"), text); });
    toggle = make("ToggleKeypose", tr("&Toggle Keypose"), none, { Qt::Key_K },
        tr("Toggle the keypose of the selected candidate (K)"));
    add = make("AddKeypose", tr("&Add Keypose at Current Frame"), none,
        { QKeySequence(Qt::Key_A), QKeySequence(Qt::Key_Insert) },
        tr("Make the current frame a keypose (A)"));
    add->setIconText(tr("Add"));
    remove = make("RemoveKeypose", tr("&Remove Keypose"), none,
        { QKeySequence(QKeySequence::Delete), QKeySequence(Qt::Key_Backspace) },
        tr("Remove the selected keypose (Delete)"));
    remove->setIconText(tr("Remove"));
    reset = make("ResetEdits", tr("Re&set to Automatic Keyposes"), none,
        { QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_R) },
        tr("Drop every edit: back to the method's keyposes (undoable)"));
    reset->setIconText(tr("Reset"));
    markTruth = make("MarkTruth", tr("Mark / Unmark &Ground Truth"), none, { Qt::Key_T },
        tr("Mark the current frame as a ground-truth keypose, or unmark it (T)"));
    settings = make("Settings", tr("&Method Parameters…"), none,
        { QKeySequence(QKeySequence::Preferences), QKeySequence(Qt::CTRL | Qt::Key_Comma) });
    settings->setMenuRole(QAction::PreferencesRole);

    // Backslash, as video editors' "zoom to sequence": Ctrl+0 is the library's tile size.
    fitAll = make("FitAll", tr("&Fit All"), none, { QKeySequence(Qt::Key_Backslash) },
        tr("Show the whole clip in the time panes (\\)"));
    zoomIn = make(
        "ZoomIn", tr("Zoom &In Time"), none, QKeySequence::keyBindings(QKeySequence::ZoomIn));
    zoomOut = make(
        "ZoomOut", tr("Zoom &Out Time"), none, QKeySequence::keyBindings(QKeySequence::ZoomOut));
    followPlayhead = make("FollowPlayhead", tr("Follow &Playhead"), none, { Qt::Key_P },
        tr("While playing, the zoomed-in time panes page along with the playhead (P); a pan "
           "by hand turns it off, Play turns it on"));
    followPlayhead->setCheckable(true);
    followPlayhead->setChecked(true);
    frameSkeleton = make("FrameSkeleton", tr("Frame &Skeleton"), none, { Qt::Key_F });
    ghosts = make("Ghosts", tr("Keypose &Ghosts"), none, { Qt::Key_G },
        tr("Show faint keypose ghosts in the 3-D view (G)"));
    ghosts->setCheckable(true);
    ghosts->setChecked(true);
    follow = make("Follow", tr("&Follow Root"), none, { QKeySequence(Qt::SHIFT | Qt::Key_F) },
        tr("The camera follows the character (Shift+F)"));
    follow->setCheckable(true);
    errorCurve = make("ErrorCurve", tr("Reconstruction &Error Curve"), none, { Qt::Key_E },
        tr("Under the speed plot: how far the clip rebuilt from the keyposes alone is from the "
           "clip at each frame (E)"));
    errorCurve->setCheckable(true);
    errorCurve->setChecked(false);
    resetLayout = make("ResetLayout", tr("Reset &Layout"), none, {});

    info = make("ClipInfo", tr("Clip &Information…"), QStyle::SP_MessageBoxInformation,
        { QKeySequence(Qt::CTRL | Qt::Key_I) });
    // Notes are a library's (library.db): the library window enables this for its clips. A
    // clip window of a single file has no place for them (no sidecar field, issue 17): off,
    // saying why.
    notes = make("Notes", tr("&Notes…"), none, { QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_N) },
        notesOffTip());
    notes->setStatusTip(notes->toolTip());
    notes->setEnabled(false);
    reanalyse
        = make("Reanalyse", tr("&Re-analyse"), QStyle::SP_BrowserReload, { QKeySequence::Refresh });

    play = make(
        "Play", tr("&Play"), QStyle::SP_MediaPlay, { Qt::Key_Space }, tr("Play / pause (Space)"));
    stepBack = make("StepBack", tr("Step &Back"), QStyle::SP_MediaSeekBackward, { Qt::Key_Left },
        tr("Previous frame (Left)"));
    stepForward = make("StepForward", tr("Step &Forward"), QStyle::SP_MediaSeekForward,
        { Qt::Key_Right }, tr("Next frame (Right)"));
    previousKeypose = make("PreviousKeypose", tr("Pre&vious Keypose"), QStyle::SP_MediaSkipBackward,
        { QKeySequence(Qt::CTRL | Qt::Key_Left), QKeySequence(Qt::Key_PageUp) },
        tr("Previous keypose (Ctrl+Left, PgUp)"));
    nextKeypose = make("NextKeypose", tr("&Next Keypose"), QStyle::SP_MediaSkipForward,
        { QKeySequence(Qt::CTRL | Qt::Key_Right), QKeySequence(Qt::Key_PageDown) },
        tr("Next keypose (Ctrl+Right, PgDn)"));
    goStart = make("GoStart", tr("Go to &Start"), none, { Qt::Key_Home });
    goEnd = make("GoEnd", tr("Go to &End"), none, { Qt::Key_End });
    faster = make("Faster", tr("F&aster"), none, { Qt::Key_BracketRight });
    slower = make("Slower", tr("S&lower"), none, { Qt::Key_BracketLeft });
    loop = make("Loop", tr("&Loop"), none, { Qt::Key_L }, tr("Loop playback (L)"));
    loop->setCheckable(true);
    loop->setChecked(true);

    for (QAction* a : owner->findChildren<QAction*>(Qt::FindDirectChildrenOnly)) {
        a->setShortcutContext(Qt::WindowShortcut);
        owner->addAction(a);
    }
}

void ClipActions::fillFileMenu(QMenu* file) const
{
    file->addAction(save);
    file->addAction(saveAs);
    file->addAction(exportKeyposes);
}

void ClipActions::fillMenuBar(QMenuBar* bar, QMenu* filtered) const
{
    const Menus m = makeMenus(bar, filtered);
    for (QMenu* menu : {m.edit, m.view, m.clip, m.playback})
        bar->addMenu(menu);
}

ClipActions::Menus ClipActions::makeMenus(QWidget* parent, QMenu* filtered) const
{
    auto* edit = new QMenu(tr("&Edit"), parent);
    edit->addActions({ undo, redo });
    edit->addSeparator();
    edit->addActions({ toggle, add, remove, reset });
    edit->addAction(markTruth);
    edit->addSeparator();
    edit->addAction(settings);

    auto* view = new QMenu(tr("&View"), parent);
    view->addActions({ fitAll, zoomIn, zoomOut, followPlayhead });
    view->addMenu(filtered);
    view->addAction(errorCurve);
    view->addSeparator();
    view->addActions({ frameSkeleton, ghosts, follow });
    view->addSeparator();
    view->addAction(resetLayout);

    auto* clip = new QMenu(tr("&Clip"), parent);
    clip->addActions({ info, notes, reanalyse, settings });
    clip->setToolTipsVisible(true); // why Notes… is off in a clip window

    auto* playback = new QMenu(tr("&Playback"), parent);
    playback->addActions(
        { play, stepBack, stepForward, previousKeypose, nextKeypose, goStart, goEnd });
    playback->addSeparator();
    playback->addActions({ slower, faster, loop });
    return { edit, view, clip, playback };
}

void ClipActions::fillToolBar(QToolBar* bar) const
{
    bar->addActions({ previousKeypose, stepBack, play, stepForward, nextKeypose });
}

} // namespace keypose::ui
