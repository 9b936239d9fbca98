// The clip view's actions (object names "action<Name>" for tests), their texts, icons and
// shortcuts, and the menus and toolbar they go into. Connections are made by their owners:
// ClipView (edit, view, clip, playback) and MainWindow (file, help).
#pragma once

#include <QObject>

class QAction;
class QMenu;
class QMenuBar;
class QToolBar;
class QUndoStack;
class QWidget;

namespace keypose::ui {

class ClipActions : public QObject {
    Q_OBJECT
public:
    // Actions are added to `owner` (shortcuts work while it is shown, Qt::WindowShortcut).
    ClipActions(QWidget* owner, QUndoStack* undo);

    // Menus of a window hosting the clip view; `fileBefore` / `fileAfter` are the host's own
    // file actions (open, recent … ; quit), the filtered-curves submenu is the view's.
    void fillMenuBar(QMenuBar* bar, QMenu* filtered) const;
    // The menus fillMenuBar adds — Edit, View, Clip, Playback — made as children of `parent`, for
    // a window that places them itself (the library window's clip page).
    struct Menus {
        QMenu* edit;
        QMenu* view;
        QMenu* clip;
        QMenu* playback;
    };
    Menus makeMenus(QWidget* parent, QMenu* filtered) const;
    void fillFileMenu(QMenu* file) const; // save, save as, export
    void fillToolBar(QToolBar* bar) const; // the transport; the host adds the rest

    QAction *save, *saveAs, *exportKeyposes;
    QAction *undo, *redo, *toggle, *add, *remove, *reset, *settings;
    QAction* markTruth; // ground truth: mark / unmark the current frame (T)
    // The time window (issue 17): fit all (\), zoom about the playhead, follow the playhead (P).
    QAction *fitAll, *zoomIn, *zoomOut, *followPlayhead, *frameSkeleton, *ghosts, *follow,
        *resetLayout;
    QAction* errorCurve; // the reconstruction-error pane under the speed plot (issue 18)
    QAction *info, *reanalyse;
    // Clip ▸ Notes… (Ctrl+Shift+N): off unless a library window hosts the view (issue 17).
    QAction* notes;
    static QString notesOffTip(); // its tooltip while off
    QAction *play, *stepBack, *stepForward, *previousKeypose, *nextKeypose, *goStart, *goEnd,
        *faster, *slower, *loop;
};

} // namespace keypose::ui
