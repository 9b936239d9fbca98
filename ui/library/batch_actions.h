// Batch actions on the library window's selection (issue 17, "many clips at once"): keypose
// thumbnails, contact sheets and keypose lists (JSON / CSV) for many clips, run on a thread of
// their own with progress and Cancel; the paths to copy and the folders to reveal. Each clip is
// done by the code the single-clip paths use (exportThumbnails as `keypose-cli thumbnails
// --library`, keyposeListJson / keyposeListCsv as the clip window's export), so the files are the
// same. A failing clip is noted and the others still run; Cancel stops after the current clip.
#pragma once

#include "core/library/library.h"
#include "ui/library/index_progress.h"

#include <QList>
#include <QObject>
#include <QSize>
#include <QString>
#include <QStringList>
#include <QUrl>
#include <QWidget>
#include <atomic>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

class QLabel;
class QMenu;
class QOffscreenSurface;
class QProgressBar;
class QPushButton;

namespace keypose::ui {

// Bvh / Keyframes: each clip as BVH, OUT/<relPath without extension>.bvh / _keyframes.bvh
// (core/io/clip_export, as `keypose-cli export`; the keyposes as the library holds them, edits
// applied), into a folder outside the library (else the exports would be indexed as clips).
enum class BatchKind { Thumbnails, ContactSheets, KeyposesJson, KeyposesCsv, Bvh, Keyframes };

struct BatchOptions {
    BatchKind kind = BatchKind::Thumbnails;
    QString folder; // where everything goes (created if missing)
    QSize size { 320, 320 }; // thumbnails and sheet cells: `keypose-cli thumbnails`' default
};

struct BatchReport {
    BatchKind kind = BatchKind::Thumbnails;
    int total = 0; // clips asked for
    int done = 0; // clips attempted (succeeded or failed) before the end or Cancel
    QStringList written; // every file written
    QStringList failures; // "relPath: why", in selection order
    bool cancelled = false;
    QString error; // the batch could not start (no output folder, no library, no OpenGL)
    // "3 clips done", "2 of 5 failed: a.bvh: …; b.bvh: …", "Cancelled: 3 of 10 clips done",
    // "Nothing exported: why".
    QString summary() const;
};

// What the batch names a clip's output after: OUT/<relPath without extension> (thumbnails go in
// that folder, as `keypose-cli thumbnails --library` writes them; a sheet, a JSON or CSV list
// beside it as "<that>_sheet.png", "<that>_keyposes.json", "<that>_keyposes.csv"). Throws
// library::LibraryError when a stored path would lead outside `folder`.
QString batchOutputBase(const QString& folder, const std::string& relPath);

// Copy Paths: the clips' absolute paths, one per line (selection order).
QString clipPathsText(const library::Library& lib, const std::vector<library::ClipRow>& clips);
// Reveal in File Manager: the folders holding the clips, each once, as file:// URLs.
QList<QUrl> revealUrls(const library::Library& lib, const std::vector<library::ClipRow>& clips);

// Runs one batch at a time. Clips are read by a Library connection of its own, on the batch's
// thread (or, without threaded OpenGL, on the GUI thread one clip per event-loop pass).
class BatchRunner : public QObject {
    Q_OBJECT
public:
    explicit BatchRunner(QObject* parent = nullptr);
    ~BatchRunner() override; // cancels and waits for the current clip

    // Call on the GUI thread. False (nothing started) while a batch runs or with no clips.
    bool start(const library::Location& where, std::vector<library::ClipRow> clips,
        const BatchOptions& options);
    // Any thread: stops after the current clip.
    void cancel() { m_cancel = true; }
    bool isRunning() const { return m_running; }
    const BatchReport& lastReport() const { return m_report; }

signals:
    // Before each clip (done: clips finished so far). Emitted on the batch's thread: connected
    // with Qt::AutoConnection it is queued to the receiver.
    void progress(int done, int total, const QString& clip);
    void finished(); // on the GUI thread; lastReport() holds the outcome

private:
    struct Job;
    void finish(); // GUI thread
    void stepInline(); // the GUI-thread fallback: one clip per call

    std::atomic<bool> m_cancel { false };
    bool m_running = false;
    BatchReport m_report;
    std::unique_ptr<Job> m_job;
    std::unique_ptr<QOffscreenSurface> m_surface;
    std::thread m_thread;
};

// The status bar's batch progress: "Exporting thumbnails 3 / 10 · bvh/07_01.bvh", a bar and
// Cancel.
class BatchProgressWidget : public ProgressStrip {
    Q_OBJECT
public:
    explicit BatchProgressWidget(QWidget* parent = nullptr);
    void setProgress(BatchKind kind, int done, int total, const QString& clip);
};

struct BatchActions {
    std::function<void(BatchKind)> run; // asks for a folder, then runs
    std::function<void()> copyPaths;
    std::function<void()> reveal;
    std::function<void()> reanalyse; // Re-analyse with Parameters… (left out when empty)
};
// "Export Keypose Thumbnails…", "Export Contact Sheets…", "Export Keyposes as JSON…" / "CSV…",
// "Export as BVH…", "Export Keyposes as Keyframes (BVH)…", "Copy Paths", "Reveal in File
// Manager", "Re-analyse with Parameters…" appended to `menu`, for `count` clips.
void addBatchMenu(QMenu& menu, int count, const BatchActions& actions);

// The parameters `after` changes from `before`, as NAME=VALUE (Params::list's names and text):
// what Re-analyse with Parameters… stores for each clip, so a clip's other overrides stay.
std::vector<std::pair<std::string, std::string>> paramChanges(
    const Params& before, const Params& after);

} // namespace keypose::ui
