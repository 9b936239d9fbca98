// The clip window: a ClipView (ui/session/clip_view.h: the panes and the parts that own the
// clip, its edits and playback) under a menu bar, a toolbar and a status bar. MainWindow wires
// them: file and help actions, recent files, drops, dialogs, the title, progress with Cancel,
// and the window's settings. Layout: docs/ui.md.
#pragma once

#include "core/keypose/params.h"
#include "core/model/clip.h"
#include "ui/dialogs/export_dialog.h"
#include "ui/session/clip_view.h"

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

class BvhExportMenu;
class KeyposeDocument;
class RankingModel;
class RankingView;
class SpeedPlot;
class ScaleSpacePlot;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    ClipView* clipView() const { return m_view; }
    // How File ▸ Open Folder…, Open Recent's libraries and a dropped folder open a library
    // (keypose_ui cannot link the library window: app/main_gui.cpp sets it). Unset: no such items.
    void setFolderOpener(std::function<void(const QString&)> opener);

    // Starts loading + analysing `path` in the background; clipReady() or loadFailed() follows.
    // An .amc finds its .asf beside it unless `asfPath` is given (or asks, when interactive).
    void openClip(const QString& path, const QString& asfPath = {});
    void openDemo();
    bool isBusy() const;
    void cancelJob(); // the running open or re-analysis; what was shown stays

    // Tests and benchmarks: no modal message boxes; messages go to lastMessage() and signals.
    void setInteractive(bool on);
    void setDiscardPrompt(DiscardPrompt prompt) { m_view->setDiscardPrompt(std::move(prompt)); }
    QString lastMessage() const { return m_lastMessage; }

    KeyposeDocument* document() const { return m_view->document(); }
    RankingModel* rankingModel() const { return m_view->rankingModel(); }
    RankingView* rankingView() const { return m_view->rankingView(); }
    SpeedPlot* speedPlot() const { return m_view->speedPlot(); }
    ScaleSpacePlot* scaleSpacePlot() const { return m_view->scaleSpacePlot(); }
    QWidget* skeletonWidget() const { return m_view->skeletonWidget(); }
    QWidget* stripWidget() const { return m_view->stripWidget(); }
    // The window as it looks, for screenshots: QWidget::grab() plus the 3-D view's picture,
    // which grab() leaves out when the view is a native child window.
    QImage snapshot();
    const Clip* clip() const;
    QString clipPath() const;
    QString sidecarFile() const; // where the edits are stored; empty for the demo clip
    int currentFrame() const;
    bool isPlaying() const;
    bool hasUnsavedEdits() const;
    const Params& params() const;
    void setParams(const Params& params); // re-analyses the open (or opening) clip
    QMessageBox* saveNotice() const { return m_saveNotice; } // the non-modal failed-save notice

    // Writes what `settings` asks into settings.dir; returns the files written. Throws
    // std::runtime_error (with a message for a person) on failure.
    QStringList exportKeyposes(const ExportSettings& settings);
    // The same in the background (what Export Keyposes does): progress and Cancel in the status
    // bar; the result, or why it failed, in the status bar and a notice that does not block.
    void startExport(const ExportSettings& settings);
    bool isExporting() const;
    QMessageBox* exportNotice() const { return m_exportNotice; }
    // File ▸ Export ▸ Clip as BVH… / Keyposes as Keyframes… (ui/session/bvh_export).
    BvhExportMenu* bvhExport() const { return m_bvhExport; }

public slots:
    // A role mapping chosen in Clip ▸ Info: remembered for the open clip's skeleton (same joint
    // names and hierarchy) and used for it and every later clip of that skeleton; re-analyses.
    void applyRoleMapping(const std::map<std::string, std::string>& mapping);
    void seekFrame(int frame);
    void seekTime(double seconds);
    void setPlaying(bool on);
    void togglePlaying();
    void setPlaybackSpeed(double factor); // 0.1–4
    void addKeyposeAtCurrentFrame() { m_view->addKeyposeAtCurrentFrame(); }
    void toggleKeypose() { m_view->toggleKeypose(); }
    void removeKeypose() { m_view->removeKeypose(); }
    void resetEdits() { m_view->resetEdits(); }
    bool saveEdits(); // to the edits store; false (and says why) if it cannot be written
    bool saveEditsAs();
    void showExportDialog();
    void showSettingsDialog();
    // The sidecar and truth file may have been changed by a script or another window: merged
    // into the document (AnnotationStore::mergeOutside). Runs when the window is
    // activated; true when the document changed.
    bool mergeOutsideChanges();

signals:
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
    void buildStatusBar();
    void connectView();
    void restoreSettings();
    void saveSettings() const;
    void onClipReady();
    void onSaveFailed(const QString& error);
    void updateTitle();
    void updateClipInfo();
    void updateFrameLabel();
    void updateRecentMenu();
    void addRecentFile(const QString& path);
    void showMessage(const QString& title, const QString& text, bool error);
    void showClipInfo();

    ClipView* m_view;
    std::shared_ptr<RoleMappingStore> m_mappings;
    std::function<void(const QString&)> m_openFolder;
    QAction* m_openFolderAction = nullptr;
    bool m_interactive = true;
    QString m_lastMessage;
    ExportSettings m_exportSettings;
    QByteArray m_defaultLayout;
    bool m_saveFailureShown = false; // the notice comes once per clip, the status bar each time
    QPointer<QMessageBox> m_saveNotice;
    QPointer<QMessageBox> m_exportNotice;
    BvhExportMenu* m_bvhExport = nullptr;

    QLabel* m_clipInfo = nullptr;
    QLabel* m_frameLabel = nullptr;
    QProgressBar* m_progress = nullptr;
    QToolButton* m_cancelButton = nullptr;
    QProgressBar* m_exportProgress = nullptr;
    QToolButton* m_exportCancel = nullptr;
    QToolButton* m_warningsButton = nullptr;
    QComboBox* m_speedCombo = nullptr;
    QMenu* m_recentMenu = nullptr;

    // The window's own actions (object names "action<Name>"); the clip's are in ClipActions.
    QAction* m_openAction;
    QAction* m_demoAction;
    QAction* m_quitAction;
};

} // namespace keypose::ui
