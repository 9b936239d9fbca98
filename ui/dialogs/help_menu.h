// The Help menu both windows share (issue 17): Keyboard Shortcuts (F1) lists every action of the
// window that has a shortcut, read from the window itself when it opens (so it never goes stale);
// Documentation shows the user guide built into the program (README and docs/*.md as Qt
// resources, drawn by QTextBrowser's Markdown); About Keypose and About Qt.
#pragma once

#include <QString>
#include <QVector>

class QAction;
class QDialog;
class QMainWindow;
class QMenu;
class QWidget;

namespace keypose::ui {

struct ShortcutEntry {
    QString menu;    // "View", "View ▸ Ghosts"; "" for actions that are in no menu
    QString action;  // the action's text without its & mnemonic
    QString keys;    // every shortcut of the action, native text, ", " between
};

// The window's actions with a shortcut, in menu order (then the ones in no menu), each once.
QVector<ShortcutEntry> shortcutsOf(const QMainWindow* window);

// Adds Help ▸ Keyboard Shortcuts (F1), Documentation, About Keypose, About Qt to the window's
// menu bar and returns the menu. The dialogs are non-modal and belong to the window.
QMenu* addHelpMenu(QMainWindow* window);

// The two dialogs, for tests (made on first use; nullptr before).
QDialog* shortcutsDialog(QMainWindow* window);
QDialog* documentationDialog(QMainWindow* window);

// The built-in documentation pages: resource path and title, in the order shown.
struct DocPage {
    QString path;
    QString title;
};
QVector<DocPage> documentationPages();

void showAbout(QWidget* parent);

}  // namespace keypose::ui
