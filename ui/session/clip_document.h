// The clip document (issue 15): one open clip and everything that owns its data — the
// KeyposeDocument (clip, analysis, edits, ground truth, undo stack), the clip session (open /
// re-analyse / cancel), the annotation store (edits and ground truth), the playback state, the compared method and
// the keypose export job. It owns no widget: a ClipView borrows one and draws it, a window shell
// (MainWindow, the library window's clip page) talks to it. Several can be open in one process,
// each with its own undo stack and annotation store. docs/ui.md, "Document and view".
#pragma once

#include "core/evaluation/fmeasure.h"
#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "ui/dialogs/export_dialog.h"

#include <QFuture>
#include <QObject>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

namespace keypose {
struct Analysis;
struct GroundTruth;
} // namespace keypose

namespace keypose::ui {

class AnnotationStore;
class ClipSession;
class KeyposeDocument;
class MethodOverlay;
class PlaybackController;

// The answer to "the edits of CLIP are not saved": what to do before the clip is replaced or
// the window closes.
enum class DiscardAnswer { Save, Discard, Cancel };
using DiscardPrompt = std::function<DiscardAnswer(const QString& clipName, const QString& why)>;

// The questions a document may have to ask a person, answered by whoever has a window: the
// clip view installs dialogs (setDialogs); a test or host may replace the discard question
// (setDiscardPrompt). Without an answer (not interactive) the document discards and gives up.
struct DocumentDialogs {
    DiscardPrompt discard;
    std::function<QString(const QString& start)> saveEditsAs; // a path, empty: cancelled
    std::function<QString(const QString& amcPath)> findSkeleton; // an .amc's .asf, empty: none
};

// The camera of the view the thumbnails are drawn like (when not the side view).
struct ExportCamera {
    bool valid = false;
    float viewMatrix[16] = {};
    float fovYDegrees = 45.0F;
};

class ClipDocument : public QObject {
    Q_OBJECT
public:
    explicit ClipDocument(QObject* parent = nullptr);
    ~ClipDocument() override; // stops the jobs (waits for them), stores a queued edit

    KeyposeDocument* document() const { return m_document; }
    ClipSession* session() const { return m_session; }
    // The clip's edits and ground truth (issue 8, 15): where they are kept (a host sets the
    // clip's home: AnnotationStore::setHome) and when they are written.
    AnnotationStore* annotations() const { return m_annotations; }
    PlaybackController* playback() const { return m_playback; }
    // "Compare with": another method's keyposes, computed off the UI thread.
    MethodOverlay* methodOverlay() const { return m_methodOverlay; }

    // Opens `path` in the background (after asking about unsaved edits); an .amc finds its .asf
    // beside it (companionFiles) unless `asfPath` is given (or asks, when interactive). clipReady() or
    // loadFailed() follows.
    void openClip(const QString& path, const QString& asfPath = {});
    // A library clip: opened with the library's `params` and, when `stored` gives one, its
    // stored analysis instead of analysing again (ClipSession::open); `libraryId` is the
    // clip's id in the library its annotations live in (ClipRef).
    void openClip(const QString& path, const Params& params,
        std::function<std::shared_ptr<const Analysis>()> stored,
        std::optional<std::int64_t> libraryId = {});
    void openDemo();

    // Tests, benchmarks and screenshots: no questions; messages go to notice() only.
    void setInteractive(bool on) { m_interactive = on; }
    bool isInteractive() const { return m_interactive; }
    void setDiscardPrompt(DiscardPrompt prompt) { m_prompt = std::move(prompt); }
    void setDialogs(DocumentDialogs dialogs) { m_dialogs = std::move(dialogs); }
    // Asks about unsaved edits (after one more save attempt); true when the clip may go.
    bool confirmDiscardEdits();

    // Edits that need no selection (the view's own act on its selected row).
    void resetEdits();
    // T: marks or unmarks `frame`; a first mark starts a truth of `category`.
    void toggleTruthAt(int frame, const std::string& category);
    void moveTruth(int from, int to); // a dragged mark
    // P, R and F of the keyposes after edits against the ground truth; nullopt without a truth
    // that can be scored (none, or one mark without a tolerance).
    std::optional<Score> truthScore() const;

    // Writes what `settings` asks into settings.dir; returns the files written. Throws
    // std::runtime_error (with a message for a person) on failure.
    QStringList exportKeyposes(const ExportSettings& settings, const ExportCamera& camera = {});
    // The same files, the pictures drawn on the export's own thread: what to write is read off
    // the document now (later edits do not change it); exportProgress() follows while it runs,
    // then exportFinished(). Throws std::runtime_error when it cannot start.
    void startExport(const ExportSettings& settings, const ExportCamera& camera = {});
    bool isExporting() const { return m_exportWatcher != nullptr; }
    // Stops the running export before its next picture; exportFinished(…, cancelled) follows.
    void cancelExport();
    // Cancels the running export and waits for its thread (closing; the destructor calls it).
    void stopExport();

signals:
    // A new clip landed: playback is at its start, before the first frame is sought and the
    // stored truth read (views set their time axis and camera here).
    void clipOpened();
    void clipReady(); // a clip's analysis (new or re-analysed) is in the document
    void reanalysed();
    void loadFailed(const QString& message);
    // Something to tell the person: `error` ones are dialogs when interactive (never from a
    // command), the rest go to the status bar.
    void notice(const QString& title, const QString& text, bool error);
    void statusMessage(const QString& text, int milliseconds);
    void exportProgress(int done, int total); // pictures written of `total`
    // The export ended: the files written (so far, when it failed or was cancelled) and why it
    // stopped (`error` empty when it did not fail).
    void exportFinished(const QStringList& files, const QString& error, bool cancelled);
    void closing(); // the document is going: views let go of its clip

private:
    struct ExportPlan;
    ExportPlan planExport(const ExportSettings& settings, const ExportCamera& camera) const;
    void openWith(const QString& path, const QString& asfPath,
        const std::function<void(const QString&, const QString&)>& open);
    void onOpened(double milliseconds, const QString& editsProblem);
    DiscardAnswer ask(const QString& clipName, const QString& why);

    KeyposeDocument* m_document;
    AnnotationStore* m_annotations;
    ClipSession* m_session;
    PlaybackController* m_playback;
    MethodOverlay* m_methodOverlay;
    DiscardPrompt m_prompt;
    DocumentDialogs m_dialogs;
    // The edits the person chose to discard (asked when the open started): not asked again
    // when the clip lands, unless they changed meanwhile.
    std::optional<KeyposeEdits> m_discarded;
    bool m_interactive = true;
    bool m_truthFallbackSaid = false; // "kept in the per-user store", once per clip
    // The background export: its pictures' future and the watcher (null when none runs).
    QFuture<QStringList> m_export;
    QObject* m_exportWatcher = nullptr;
    bool m_exportCancelled = false;
};

} // namespace keypose::ui
