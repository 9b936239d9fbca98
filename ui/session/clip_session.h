// The clip session: which clip is open (its path, the skeleton file), the method's parameters,
// and the one running job — open, re-analyse, cancel — on a worker thread, with progress. The
// clip itself lives in the document beside its analysis (KeyposeDocument::clip()).
#pragma once

#include "core/clipdata/clip_ref.h"
#include "core/keypose/extractor.h"
#include "core/keypose/params.h"
#include "core/model/clip.h"

#include <QElapsedTimer>
#include <QFuture>
#include <QObject>
#include <QString>
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

namespace keypose {
class RoleMappingStore;
}

namespace keypose::ui {

class AnnotationStore;
class KeyposeDocument;

class ClipSession : public QObject {
    Q_OBJECT
public:
    ClipSession(KeyposeDocument* document, AnnotationStore* store, QObject* parent = nullptr);
    // Cancels every job still running and waits for it (a cancelled analysis stops at its next
    // step), so no worker outlives the window.
    ~ClipSession() override;

    // Loads and analyses `path` (an .amc with `asfPath`, found beside it by the caller) with
    // the current parameters; opened() or failed() follows. Supersedes (and cancels) any job.
    void open(const QString& path, const QString& asfPath = {});
    // A stored analysis of the clip being opened (a library's cache), asked on the worker thread
    // once the file is read; null when none is valid for it (then the clip is analysed).
    using StoredAnalysis = std::function<std::shared_ptr<const Analysis>()>;
    // Opens `path` with `params`, which become the session's once it opens (a library clip: the
    // library's parameters and the clip's overrides; their frame rate is the one read). When
    // `stored` gives an analysis of as many frames as the file has, it is shown as it is: the
    // clip is not analysed again (issue 15). Re-analysing later uses `params`. `libraryId`:
    // the clip's id in the library its annotations live in (ClipRef), when it has one.
    void open(const QString& path, const QString& asfPath, const Params& params,
              StoredAnalysis stored, std::optional<std::int64_t> libraryId = {});
    void openDemo();
    // New parameters. While a clip is opening, that open restarts with them (it is not
    // dropped); otherwise the open clip is re-analysed, keeping its edits.
    void setParams(const Params& params);
    void reanalyse() { setParams(m_params); }
    // Stops the running job; the clip that was shown stays. cancelled() follows.
    void cancel();

    const Params& params() const { return m_params; }
    bool isBusy() const { return m_job != nullptr; }
    bool isOpening() const { return m_job && m_job->kind != Kind::Reanalyse; }
    QString clipPath() const { return m_clipPath; } // empty for the demo clip
    QString asfPath() const { return m_asfPath; }
    bool hasClip() const;

    // Asked on the UI thread when a loaded clip is about to replace the one shown (edits made
    // meanwhile are then flushed or confirmed); false keeps the shown clip.
    void setReplaceGuard(std::function<bool()> guard) { m_guard = std::move(guard); }
    // Role mappings remembered per skeleton (issue 10): a clip whose skeleton has one is
    // analysed with it, unless the parameters carry a mapping of their own. Null: none.
    void setMappingStore(std::shared_ptr<RoleMappingStore> store) { m_mappings = std::move(store); }
    RoleMappingStore* mappingStore() const { return m_mappings.get(); }
    // The analysis step (default keypose::analyze), run on the worker thread: a seam for tests
    // that count how often a clip is analysed. Set before any job runs.
    using Analyser = std::function<Analysis(const Clip&, const Params&, const AnalyzeControl&)>;
    void setAnalyser(Analyser analyser) { m_analyser = std::move(analyser); }

signals:
    void started(const QString& what);
    // fraction in [0, 1] of the analysis, or < 0 while the file is read.
    void progress(double fraction, const QString& step);
    void finished(); // the job ended, however; isBusy() is false
    void opened(double milliseconds, const QString& editsProblem);
    void reanalysed(double milliseconds);
    void failed(const QString& message, bool reanalysis, const QString& path);
    void cancelled();
    void paramsChanged();

private:
    enum class Kind { Open, Demo, Reanalyse };
    struct Result;
    struct Job {
        int id = 0;
        Kind kind = Kind::Open;
        QString path, asfPath;
        Params params;
        bool ownParams = false; // params given with the open: the session's once it opens
        StoredAnalysis stored;
        std::optional<std::int64_t> libraryId;
        std::shared_ptr<std::atomic<bool>> cancel;
    };
    void start(Job job); // job.id and job.cancel are set here
    void apply(const Job& job, Result result);

    KeyposeDocument* m_document;
    AnnotationStore* m_store;
    Params m_params;
    QString m_clipPath;
    QString m_asfPath;
    std::unique_ptr<Job> m_job; // the job whose result will be shown
    int m_lastId = 0;
    // Every job not yet finished, superseded ones included (cancelled, awaited on destruction).
    std::vector<std::pair<QFuture<void>, std::shared_ptr<std::atomic<bool>>>> m_live;
    std::function<bool()> m_guard;
    std::shared_ptr<RoleMappingStore> m_mappings;
    Analyser m_analyser;
};

} // namespace keypose::ui
