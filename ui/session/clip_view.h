// The clip view: one clip document's panes (3-D view, ranking, u(f), timeline, speed and
// scale-space plots, keypose strip) in their splitters, and the actions that act on it. It
// borrows a ClipDocument (ui/session/clip_document.h: the clip, its analysis, annotations,
// undo stack, playback and export job), which its host owns. A QWidget component: MainWindow
// embeds it as its central widget; the library window hosts it in a QStackedWidget beside its
// own pages. Layout: docs/ui.md.
#pragma once

#include "ui/session/clip_document.h"

#include <QImage>
#include <QWidget>
#include <functional>
#include <memory>
#include <optional>

class QComboBox;
class QLabel;
class QMenu;
class QSettings;
class QSplitter;

namespace keypose {
struct Analysis;
}

namespace keypose::ui {

class ClipActions;
class ClipSession;
class DescentPlot;
class ErrorPlot;
class KeyposeDocument;
class KeyposeStrip;
class MethodOverlay;
class PlaybackController;
class RankingModel;
class RankingView;
class ScaleSpacePlot;
class SkeletonView;
class SpeedPlot;
class TimeAxisGroup;
class TimeOverview;
class Timeline;

// Adds a host's own entries (e.g. the library's "Find Similar Poses") to a keypose's menu.
using FrameMenuExtender = std::function<void(QMenu& menu, int frame)>;

class ClipView : public QWidget {
    Q_OBJECT
public:
    // Borrows `document` (its host owns it and outlives the view, or closes it first: the view
    // then lets go of its clip and shows nothing).
    explicit ClipView(ClipDocument* document, QWidget* parent = nullptr);
    ~ClipView() override;

    ClipDocument* clipDocument() const { return m_doc; }
    RankingModel* rankingModel() const { return m_rankingModel; }
    Timeline* timeline() const { return m_timeline; }
    // The time window every time pane shows (issue 17) and the overview strip of the whole clip
    // (shown while the window shows less than all of it).
    TimeAxisGroup* timeAxis() const { return m_timeAxis; }
    TimeOverview* timeOverview() const { return m_overview; }
    // The keyposes handed to the 3-D view as ghosts: those inside the time window (the view
    // keeps at most its own window's worth of them, SkeletonView::ghostFrames); a clip with more
    // keyposes than SkeletonView::kMaxGhosts has at most kLongClipGhosts drawn.
    const std::vector<int>& ghostCandidates() const { return m_ghostKeys; }
    static constexpr int kLongClipGhosts = 16;
    QString scoreText() const; // what the evaluation bar shows beside the keypose count
    // "Compare with": a name from keyposeMethods() other than "adaptive", or empty for none.
    void setCompareMethod(const QString& name);
    ClipActions* clipActions() const { return m_actions; }
    QMenu* filteredCurvesMenu() const { return m_filteredMenu; }

    RankingView* rankingView() const { return m_rankingView; }
    SpeedPlot* speedPlot() const { return m_speedPlot; }
    ErrorPlot* errorPlot() const { return m_errorPlot; } // hidden unless View ▸ Error Curve
    ScaleSpacePlot* scaleSpacePlot() const { return m_scalePlot; }
    QWidget* skeletonWidget() const { return m_viewWidget; }
    QWidget* stripWidget() const { return m_stripWidget; }
    int selectedCandidate() const { return m_selectedCandidate; }

    // Draws the 3-D view's own picture over `image` (a grab of `top`): QWidget::grab() leaves
    // it out when the view is a native child window.
    void paintViewInto(QImage& image, QWidget* top) const;
    // The 3-D view's camera, for thumbnails drawn as the view shows the clip.
    ExportCamera exportCamera() const;
    bool hasRenderer() const;

    // Splitters, playback and view toggles, F[V,f] overlays (QSettings group of the host).
    void restoreLayout(QSettings& settings);
    void saveLayout(QSettings& settings) const;
    void resetLayout();

public slots:
    void addKeyposeAtCurrentFrame();
    // The menu of one frame (a keypose in the strip, a row of the ranking): go to it, make it a
    // keypose or not, then the host's entries. The caller owns it (the context menus exec it;
    // tests trigger its actions).
    QMenu* frameMenu(int frame, QWidget* parent);
    void setFrameMenuExtender(FrameMenuExtender extender) { m_frameMenuExtender = std::move(extender); }
    void toggleKeypose(); // the selected ranking row, else the current frame
    void removeKeypose(); // the selected row's keypose, else the one at the current frame
    void toggleTruthAtCurrentFrame(); // T: mark or unmark the current frame

signals:
    void firstFrameDrawn(); // the 3-D view painted the clip for the first time

private:
    void buildPanes();
    void installDialogs();
    void onClosing();
    QWidget* buildEvaluationBar();
    void updateScore();
    void onTruthChanged();
    void connectActions();
    void onOpened();
    void onAnalysisChanged();
    void onEditsChanged();
    void onFrameChanged(int frame);
    void onRowSelected(int row);
    void showSelection(int candidate);
    void onTimeRangeChanged();
    void updateGhostKeys(bool always = false);
    void rebuildFilteredMenu();
    void applyFilteredScales();

    ClipDocument* m_doc;
    KeyposeDocument* m_document; // m_doc's
    PlaybackController* m_playback; // m_doc's
    RankingModel* m_rankingModel;
    FrameMenuExtender m_frameMenuExtender;
    ClipActions* m_actions;
    bool m_waitingFirstFrame = false;
    bool m_restoringSelection = false;
    bool m_newClip = false;
    int m_selectedCandidate = -1;
    int m_selectedFrame = -1; // the selected row's frame, kept across a re-analysis

    QWidget* m_viewWidget = nullptr;
    QWidget* m_stripWidget = nullptr;
    SkeletonView* m_skeletonView = nullptr;
    KeyposeStrip* m_strip = nullptr;
    RankingView* m_rankingView = nullptr;
    DescentPlot* m_descentPlot = nullptr;
    SpeedPlot* m_speedPlot = nullptr;
    ErrorPlot* m_errorPlot = nullptr;
    ScaleSpacePlot* m_scalePlot = nullptr;
    Timeline* m_timeline = nullptr;
    TimeAxisGroup* m_timeAxis = nullptr;
    TimeOverview* m_overview = nullptr;
    std::vector<int> m_ghostKeys;
    QSplitter* m_mainSplitter = nullptr;
    QSplitter* m_topSplitter = nullptr;
    QSplitter* m_plotSplitter = nullptr;
    QSplitter* m_rankSplitter = nullptr;
    QMenu* m_filteredMenu = nullptr;
    QLabel* m_scoreLabel = nullptr;
    QComboBox* m_categoryCombo = nullptr;
    QComboBox* m_methodCombo = nullptr;
};

} // namespace keypose::ui
