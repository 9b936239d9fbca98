// The clip window: a ClipDocument (ui/session/clip_document.h: the clip, its analysis,
// annotations, undo stack, playback and export job), a ClipView that draws it, and the shared
// clip chrome (ClipShell: the clip's menus, toolbar controls, status indicators and dialogs).
// MainWindow adds its own: open, recent files, drops, the parameters, the title and the window's
// settings. Callers act on the document and the actions, not through the window. docs/ui.md.
#pragma once

#include "core/keypose/params.h"
#include "core/model/clip.h"
// The parts callers reach through clipDocument(), clipView() and clipShell().
#include "ui/models/keypose_document.h"
#include "ui/session/annotation_store.h"
#include "ui/session/clip_document.h"
#include "ui/session/clip_session.h"
#include "ui/session/clip_shell.h"
#include "ui/session/clip_view.h"
#include "ui/session/playback_controller.h"

#include <QMainWindow>
#include <QMessageBox>
#include <QPointer>
#include <functional>
#include <map>
#include <memory>
#include <string>

class QAction;
class QComboBox;
class QLabel;
class QMenu;

class QProgressBar;
class QToolButton;

namespace keypose {
class RoleMappingStore;
}

namespace keypose::ui {

class ClipShell;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    ClipDocument* clipDocument() const { return m_doc; }
    ClipView* clipView() const { return m_view; }
    ClipShell* clipShell() const { return m_shell; }
    // How File ▸ Open Folder…, Open Recent's libraries and a dropped folder open a library
    // (keypose_ui cannot link the library window: app/main_gui.cpp sets it). Unset: no such items.
    void setFolderOpener(std::function<void(const QString&)> opener);

    // Starts loading + analysing `path` in the background (ClipDocument::openClip); the
    // document's clipReady() or loadFailed() follows, and the file goes into Open Recent.
    void openClip(const QString& path, const QString& asfPath = {});

    // Tests and benchmarks: no modal message boxes; messages go to lastMessage() and signals.
    void setInteractive(bool on);
    QString lastMessage() const;

    // The window as it looks, for screenshots: QWidget::grab() plus the 3-D view's picture,
    // which grab() leaves out when the view is a native child window.
    QImage snapshot();
    const Params& params() const;
    void setParams(const Params& params); // re-analyses the open (or opening) clip; stored

public slots:
    // A role mapping chosen in Clip ▸ Info: remembered for the open clip's skeleton (same joint
    // names and hierarchy) and used for it and every later clip of that skeleton; re-analyses.
    void applyRoleMapping(const std::map<std::string, std::string>& mapping);
    void showSettingsDialog();
    // The sidecar and truth file may have been changed by a script or another window: merged
    // into the document (AnnotationStore::mergeOutside). Runs when the window is
    // activated; true when the document changed.
    bool mergeOutsideChanges();

signals:
    // Relayed from the document and the view, for tests and benchmarks.
    void clipReady(); // a clip's analysis is applied to every view
    void loadFailed(const QString& message);
    void firstFrameDrawn(); // the 3-D view painted the clip for the first time
    void editsSaved(const QString& path);

protected:
    void closeEvent(QCloseEvent* event) override;
    void changeEvent(QEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;

private:
    void buildActions();
    void buildMenus();
    void buildToolBar();
    void connectView();
    void restoreSettings();
    void saveSettings() const;
    void updateTitle();
    void updateRecentMenu();
    void addRecentFile(const QString& path);
    void showMessage(const QString& title, const QString& text, bool error);

    ClipDocument* m_doc;
    ClipView* m_view;
    ClipShell* m_shell;
    std::shared_ptr<RoleMappingStore> m_mappings;
    std::function<void(const QString&)> m_openFolder;
    QAction* m_openFolderAction = nullptr;
    QByteArray m_defaultLayout;
    QMenu* m_recentMenu = nullptr;

    // The window's own actions (object names "action<Name>"); the clip's are in ClipActions.
    QAction* m_openAction;
    QAction* m_demoAction;
    QAction* m_quitAction;
};

} // namespace keypose::ui
