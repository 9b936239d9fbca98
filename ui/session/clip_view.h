// The clip view: one clip's panes (3-D view, ranking, u(f), timeline, speed and scale-space
// plots, keypose strip) in their splitters, with the parts that own its data — the document,
// the clip session (open / re-analyse / cancel), the edits store and the playback controller —
// and the actions that act on it. A QWidget component: MainWindow embeds it as its central
// widget; a library window can host it in a QStackedWidget beside its own pages. Layout:
// docs/ui.md.
#pragma once

#include "core/evaluation/fmeasure.h"
#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "ui/dialogs/export_dialog.h"

#include <QFuture>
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
class AnnotationStore;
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

// The answer to "the edits of CLIP are not saved": what to do before the clip is replaced or
// the window closes.
enum class DiscardAnswer { Save, Discard, Cancel };
// Adds a host's own entries (e.g. the library's "Find Similar Poses") to a keypose's menu.
using FrameMenuExtender = std::function<void(QMenu& menu, int frame)>;
using DiscardPrompt = std::function<DiscardAnswer(const QString& clipName, const QString& why)>;

class ClipView : public QWidget {
    Q_OBJECT
public:
    explicit ClipView(QWidget* parent = nullptr);
    ~ClipView() override;

    // Opens `path` in the background (after asking about unsaved edits); an .amc finds its .asf
    // beside it unless `asfPath` is given (or asks, when interactive). clipReady() or
    // loadFailed() follows.
    void openClip(const QString& path, const QString& asfPath = {});
    // A library clip: opened with the library's `params` and, when `stored` gives one, its
    // stored analysis instead of analysing again (ClipSession::open).
    void openClip(const QString& path, const Params& params,
                  std::function<std::shared_ptr<const Analysis>()> stored,
                  std::optional<std::int64_t> libraryId = {});
    void openDemo();

    // Tests, benchmarks and screenshots: no modal dialogs; messages go to notice() only.
    void setInteractive(bool on) { m_interactive = on; }
    bool isInteractive() const { return m_interactive; }
    // The Save / Discard / Cancel question; the default asks with a message box when
    // interactive and discards otherwise.
    void setDiscardPrompt(DiscardPrompt prompt) { m_prompt = std::move(prompt); }
    // Asks about unsaved edits (after one more save attempt); true when the clip may go.
    bool confirmDiscardEdits();

    KeyposeDocument* document() const { return m_document; }
    RankingModel* rankingModel() const { return m_rankingModel; }
    ClipSession* session() const { return m_session; }
    // The clip's edits and ground truth (issue 8, 15): where they are kept (a host sets the
    // clip's home: AnnotationStore::setHome) and when they are written.
    AnnotationStore* annotations() const { return m_annotations; }
    MethodOverlay* methodOverlay() const { return m_methodOverlay; }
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
    // P, R and F of the keyposes after edits against the ground truth; nullopt without a truth
    // that can be scored (none, or one mark without a tolerance).
    std::optional<Score> truthScore() const;
    QString scoreText() const; // what the evaluation bar shows beside the keypose count
    // "Compare with": a name from keyposeMethods() other than "adaptive", or empty for none.
    void setCompareMethod(const QString& name);
    PlaybackController* playback() const { return m_playback; }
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
    // Writes what `settings` asks into settings.dir; returns the files written. Throws
    // std::runtime_error (with a message for a person) on failure.
    QStringList exportKeyposes(const ExportSettings& settings);
    // The same files, the pictures drawn on the export's own thread so the window keeps
    // painting: what to write is read off the document now (later edits do not change it);
    // exportProgress() follows while it runs, then exportFinished(). Throws std::runtime_error
    // when it cannot start (no clip, a folder that cannot be made, an export running).
    void startExport(const ExportSettings& settings);
    bool isExporting() const { return m_exportWatcher != nullptr; }
    // Stops the running export before its next picture; exportFinished(…, cancelled) follows.
    void cancelExport();
    // Cancels the running export and waits for its thread (closing; the destructor calls it).
    void stopExport();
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
    void resetEdits();
    void toggleTruthAtCurrentFrame(); // T: mark or unmark the current frame
    void moveTruth(int from, int to); // a dragged mark

signals:
    void clipReady(); // a clip's analysis is applied to every view
    void loadFailed(const QString& message);
    void firstFrameDrawn(); // the 3-D view painted the clip for the first time
    // Something to tell the person: `error` ones are dialogs when interactive (never from a
    // command), the rest go to the status bar.
    void notice(const QString& title, const QString& text, bool error);
    void statusMessage(const QString& text, int milliseconds);
    void exportProgress(int done, int total); // pictures written of `total`
    // The export ended: the files written (so far, when it failed or was cancelled) and why it
    // stopped (`error` empty when it did not fail).
    void exportFinished(const QStringList& files, const QString& error, bool cancelled);

private:
    struct ExportPlan;
    ExportPlan planExport(const ExportSettings& settings) const;
    void buildPanes();
    // Asks about unsaved edits and finds an .amc's .asf, then calls `open(path, asf)`.
    void openWith(const QString& path, const QString& asfPath,
                  const std::function<void(const QString&, const QString&)>& open);
    QWidget* buildEvaluationBar();
    void updateScore();
    void onTruthChanged();
    void connectActions();
    void onOpened(double milliseconds, const QString& editsProblem);
    void onAnalysisChanged();
    void onEditsChanged();
    void onFrameChanged(int frame);
    void onRowSelected(int row);
    void showSelection(int candidate);
    void onTimeRangeChanged();
    void updateGhostKeys(bool always = false);
    void rebuildFilteredMenu();
    void applyFilteredScales();
    DiscardAnswer ask(const QString& clipName, const QString& why);

    KeyposeDocument* m_document;
    RankingModel* m_rankingModel;
    FrameMenuExtender m_frameMenuExtender;
    AnnotationStore* m_annotations;
    ClipSession* m_session;
    PlaybackController* m_playback;
    ClipActions* m_actions;
    DiscardPrompt m_prompt;
    // The edits the person chose to discard (asked when the open started): not asked again
    // when the clip lands, unless they changed meanwhile.
    std::optional<KeyposeEdits> m_discarded;
    bool m_interactive = true;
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
    MethodOverlay* m_methodOverlay = nullptr;
    QLabel* m_scoreLabel = nullptr;
    QComboBox* m_categoryCombo = nullptr;
    QComboBox* m_methodCombo = nullptr;
    bool m_truthFallbackSaid = false; // "kept in the per-user store", once per clip
    // The background export: its pictures' future and the watcher (null when none runs).
    QFuture<QStringList> m_export;
    QObject* m_exportWatcher = nullptr;
    bool m_exportCancelled = false;
};

} // namespace keypose::ui
