// The clip window: opens a clip (off the UI thread), shows the 3-D view, the ranking, the timeline,
// the speed and scale-space plots and the keypose strip in step, plays the clip back, takes keypose
// edits as undo commands and stores them in the clip's sidecar file. Layout: docs/ui.md.
#pragma once

#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "core/model/clip.h"
#include "ui/dialogs/export_dialog.h"

#include <QElapsedTimer>
#include <QMainWindow>
#include <QPointer>
#include <QTimer>
#include <functional>
#include <memory>

class QAction;
class QActionGroup;
class QComboBox;
class QLabel;
class QMenu;
class QProgressBar;
class QSplitter;
class QToolButton;

namespace keypose {
struct Analysis;
}

namespace keypose::ui {

class KeyposeDocument;
class RankingModel;
class RankingView;
class SpeedPlot;
class ScaleSpacePlot;
class DescentPlot;
class Timeline;
class TimeAxisGroup;
class SkeletonView;
class KeyposeStrip;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Starts loading + analysing `path` in the background; clipReady() or loadFailed() follows.
    // An .amc finds its .asf beside it unless `asfPath` is given (or asks, when interactive).
    void openClip(const QString& path, const QString& asfPath = {});
    void openDemo();
    bool isBusy() const { return m_busy; }

    // Tests and benchmarks: no modal message boxes; messages go to lastMessage() and signals.
    void setInteractive(bool on) { m_interactive = on; }
    QString lastMessage() const { return m_lastMessage; }

    KeyposeDocument* document() const { return m_document; }
    RankingModel* rankingModel() const { return m_rankingModel; }
    RankingView* rankingView() const { return m_rankingView; }
    SpeedPlot* speedPlot() const { return m_speedPlot; }
    ScaleSpacePlot* scaleSpacePlot() const { return m_scalePlot; }
    QWidget* skeletonWidget() const { return m_viewWidget; }
    // The window as it looks, for screenshots: QWidget::grab() plus the 3-D view's picture,
    // which grab() leaves out when the view is a native child window.
    QImage snapshot();
    QWidget* stripWidget() const { return m_stripWidget; }
    const Clip* clip() const { return m_clip.get(); }
    QString clipPath() const { return m_clipPath; }
    QString sidecarFile() const;  // empty for the demo clip
    int currentFrame() const { return m_frame; }
    bool isPlaying() const { return m_timer.isActive(); }
    bool hasUnsavedEdits() const;
    const Params& params() const { return m_params; }
    void setParams(const Params& params);  // re-analyses the open clip, keeping edits

    // Writes what `settings` asks into settings.dir; returns the files written. Throws
    // std::runtime_error (with a message for a person) on failure.
    QStringList exportKeyposes(const ExportSettings& settings);

public slots:
    void seekFrame(int frame);
    void seekTime(double seconds);
    void setPlaying(bool on);
    void togglePlaying();
    void setPlaybackSpeed(double factor);  // 0.1–4
    void addKeyposeAtCurrentFrame();
    void toggleKeypose();  // the selected ranking row, else the current frame
    void removeKeypose();  // the selected row's keypose, else the one at the current frame
    void resetEdits();
    bool saveEdits();      // to the sidecar; false (and says why) if it cannot be written
    bool saveEditsAs();
    void showExportDialog();
    void showSettingsDialog();

signals:
    void clipReady();            // a clip's analysis is applied to every view
    void loadFailed(const QString& message);
    void firstFrameDrawn();      // the 3-D view painted the clip for the first time
    void editsSaved(const QString& path);

protected:
    void closeEvent(QCloseEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;

private:
    struct LoadResult;
    void buildActions();
    void buildMenus();
    void buildToolBar();
    void buildCentral();
    void restoreSettings();
    void saveSettings() const;
    void startJob(std::function<LoadResult()> job, const QString& what);
    void applyResult(LoadResult result);
    void onEditsChanged();
    void onRowSelected(int row);
    void selectCandidate(int candidate);
    void tick();
    void updateTitle();
    void updateClipInfo();
    void updateFrameLabel();
    void updateRecentMenu();
    void addRecentFile(const QString& path);
    void rebuildFilteredMenu();
    void applyFilteredScales();
    void jumpKeypose(int direction);
    void stepFrames(int delta);
    void showMessage(const QString& title, const QString& text, bool error);
    void showClipInfo();
    bool writeSidecar(const QString& path, QString* error);
    bool confirmDiscardEdits();

    KeyposeDocument* m_document;
    RankingModel* m_rankingModel;
    std::shared_ptr<const Clip> m_clip;
    QString m_clipPath;   // empty for the demo clip
    QString m_asfPath;
    Params m_params;
    bool m_interactive = true;
    bool m_busy = false;
    int m_jobId = 0;
    QString m_lastMessage;
    bool m_waitingFirstFrame = false;

    // Edits storage: every edit is written to the sidecar at once (docs/ui.md); these track what
    // is on disk so the title can show "*" while something is not stored.
    KeyposeEdits m_storedEdits;
    QString m_saveError;
    bool m_saveErrorShown = false;

    // Playback: the position advances by elapsed wall time × fps × speed (not by timer ticks).
    QTimer m_timer;
    QElapsedTimer m_clock;
    double m_playOrigin = 0.0;  // fractional frame at m_clock's start
    double m_speed = 1.0;
    bool m_ticking = false;
    int m_frame = 0;
    int m_selectedCandidate = -1;

    // Widgets.
    QWidget* m_viewWidget = nullptr;
    QWidget* m_stripWidget = nullptr;
    SkeletonView* m_skeletonView = nullptr;
    KeyposeStrip* m_strip = nullptr;
    RankingView* m_rankingView = nullptr;
    DescentPlot* m_descentPlot = nullptr;
    SpeedPlot* m_speedPlot = nullptr;
    ScaleSpacePlot* m_scalePlot = nullptr;
    Timeline* m_timeline = nullptr;
    TimeAxisGroup* m_timeAxis = nullptr;
    QSplitter* m_mainSplitter = nullptr;
    QSplitter* m_topSplitter = nullptr;
    QSplitter* m_plotSplitter = nullptr;
    QSplitter* m_rankSplitter = nullptr;
    QLabel* m_clipInfo = nullptr;
    QLabel* m_frameLabel = nullptr;
    QProgressBar* m_progress = nullptr;
    QToolButton* m_warningsButton = nullptr;
    QComboBox* m_speedCombo = nullptr;
    QMenu* m_recentMenu = nullptr;
    QMenu* m_filteredMenu = nullptr;
    ExportSettings m_exportSettings;

    // Actions (object names "action<Name>" for tests).
    QAction* m_openAction;
    QAction* m_demoAction;
    QAction* m_saveAction;
    QAction* m_saveAsAction;
    QAction* m_exportAction;
    QAction* m_quitAction;
    QAction* m_undoAction;
    QAction* m_redoAction;
    QAction* m_toggleAction;
    QAction* m_addAction;
    QAction* m_removeAction;
    QAction* m_resetAction;
    QAction* m_settingsAction;
    QAction* m_fitAction;
    QAction* m_zoomInAction;
    QAction* m_zoomOutAction;
    QAction* m_frameAction;
    QAction* m_ghostsAction;
    QAction* m_followAction;
    QAction* m_resetLayoutAction;
    QAction* m_infoAction;
    QAction* m_reanalyseAction;
    QAction* m_playAction;
    QAction* m_stepBackAction;
    QAction* m_stepForwardAction;
    QAction* m_prevKeyAction;
    QAction* m_nextKeyAction;
    QAction* m_startAction;
    QAction* m_endAction;
    QAction* m_fasterAction;
    QAction* m_slowerAction;
    QAction* m_loopAction;
    QAction* m_aboutAction;
    QAction* m_aboutQtAction;
    QByteArray m_defaultLayout;
};

}  // namespace keypose::ui
