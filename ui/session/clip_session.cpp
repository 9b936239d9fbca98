#include "ui/session/clip_session.h"

#include "core/clipdata/clip_home.h"
#include "core/kinematics/role_mapping_store.h"

#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/model/demo_clip.h"
#include "ui/models/keypose_document.h"
#include "ui/session/annotation_store.h"

#include <QFileInfo>
#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <chrono>

namespace keypose::ui {

namespace {

double nowMs()
{
    using namespace std::chrono;
    return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

} // namespace

struct ClipSession::Result {
    std::shared_ptr<const Clip> clip;
    std::shared_ptr<const Clip> drawClip; // upright (clip itself when +Y up); opens only
    std::shared_ptr<const Analysis> analysis;
    QString error; // empty on success
    bool cancelled = false;
    double milliseconds = 0.0;
};

ClipSession::ClipSession(KeyposeDocument* document, AnnotationStore* store, QObject* parent)
    : QObject(parent)
    , m_document(document)
    , m_store(store)
{
}

ClipSession::~ClipSession()
{
    for (auto& [future, cancel] : m_live)
        cancel->store(true);
    for (auto& [future, cancel] : m_live)
        future.waitForFinished();
}

bool ClipSession::hasClip() const
{
    return m_document->clip() != nullptr;
}

void ClipSession::open(const QString& path, const QString& asfPath)
{
    start({.kind = Kind::Open, .path = path, .asfPath = asfPath, .params = m_params});
}

void ClipSession::open(const QString& path, const QString& asfPath, const Params& params,
    StoredAnalysis stored, std::optional<std::int64_t> libraryId)
{
    start({.kind = Kind::Open, .path = path, .asfPath = asfPath, .params = params,
        .ownParams = true, .stored = std::move(stored), .libraryId = libraryId});
}

void ClipSession::openDemo()
{
    start({.kind = Kind::Demo, .params = m_params});
}

void ClipSession::setParams(const Params& params)
{
    m_params = params;
    emit paramsChanged();
    if (isOpening()) // the open goes on, with these (a stored analysis is for other ones)
        start({.kind = m_job->kind, .path = m_job->path, .asfPath = m_job->asfPath,
            .params = m_params, .libraryId = m_job->libraryId});
    else if (hasClip())
        start({.kind = Kind::Reanalyse, .path = m_clipPath, .asfPath = m_asfPath,
            .params = m_params});
}

void ClipSession::cancel()
{
    if (!m_job)
        return;
    m_job->cancel->store(true);
    m_job.reset(); // its result is dropped when it comes
    emit cancelled();
    emit finished();
}

void ClipSession::start(Job job)
{
    if (m_job)
        m_job->cancel->store(true); // superseded: stop it at its next step
    job.id = ++m_lastId;
    job.cancel = std::make_shared<std::atomic<bool>>(false);
    m_job = std::make_unique<Job>(job);
    const Job jobCopy = std::move(job);
    const Kind kind = jobCopy.kind;
    const QString path = jobCopy.path;
    const QString asfPath = jobCopy.asfPath;
    const Params params = jobCopy.params;
    std::shared_ptr<const Clip> shown = m_document->sharedClip();
    // Progress is called on the worker thread; at most every 50 ms it is queued to this object
    // (which outlives the worker: the destructor waits).
    const int id = jobCopy.id;
    auto report = [this, id](double fraction, const QString& step) {
        QMetaObject::invokeMethod(
            this,
            [this, id, fraction, step] {
                if (m_job && m_job->id == id)
                    emit progress(fraction, step);
            },
            Qt::QueuedConnection);
    };
    const Analyser analyser = m_analyser ? m_analyser : Analyser(&keypose::analyze);
    auto work = [kind, path, asfPath, params, shown, cancel = jobCopy.cancel, report,
                    mappings = m_mappings, analyser, stored = jobCopy.stored,
                    ownParams = jobCopy.ownParams] {
        Result r;
        const double t0 = nowMs();
        try {
            std::shared_ptr<const Clip> clip;
            if (kind == Kind::Reanalyse) {
                clip = shown;
            } else if (kind == Kind::Demo) {
                clip = std::make_shared<Clip>(makeDemoClip());
            } else {
                report(-1.0, QObject::tr("Reading"));
                LoadOptions options;
                options.asfPath = asfPath.toStdString();
                if (ownParams && params.fps > 0) // read as the library reads it
                    options.fps = params.fps;
                clip = std::make_shared<Clip>(loadClip(path.toStdString(), options));
            }
            AnalyzeControl control;
            control.cancel = cancel.get();
            double lastReport = 0.0;
            control.progress = [&lastReport, &report](double fraction, const char* step) {
                const double now = nowMs();
                if (now - lastReport < 50.0 && fraction < 1.0)
                    return; // throttled: the UI needs ~20 updates a second at most
                lastReport = now;
                report(fraction, QString::fromUtf8(step));
            };
            // A mapping the user set for this skeleton (same joint names and hierarchy).
            const Params used = withRememberedMapping(params, clip->skeleton, mappings.get());
            if (stored)
                r.analysis = stored();
            if (r.analysis && r.analysis->frames != clip->motion.frameCount())
                r.analysis.reset(); // stored for another version of the file
            if (!r.analysis)
                r.analysis = std::make_shared<Analysis>(analyser(*clip, used, control));
            // The upright copy the views draw, here rather than on the UI thread (for an hour
            // clip it copies the whole motion matrix). A re-analysis keeps the shown one.
            if (kind != Kind::Reanalyse)
                r.drawClip = makeDrawClip(clip, r.analysis->roles.up);
            r.clip = std::move(clip);
        } catch (const AnalysisCancelled&) {
            r.cancelled = true;
        } catch (const std::exception& e) {
            r.error = QString::fromStdString(e.what());
        }
        r.milliseconds = nowMs() - t0;
        return r;
    };

    auto* watcher = new QFutureWatcher<Result>(this);
    QFuture<Result> future = QtConcurrent::run(std::move(work));
    m_live.emplace_back(QFuture<void>(future), jobCopy.cancel);
    connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, jobCopy] {
        Result r = watcher->result();
        watcher->deleteLater();
        std::erase_if(m_live, [&](const auto& live) { return live.second == jobCopy.cancel; });
        if (!m_job || m_job->id != jobCopy.id)
            return; // superseded or cancelled
        m_job.reset();
        apply(jobCopy, std::move(r));
        emit finished();
    });
    watcher->setFuture(future);

    const QString name = kind == Kind::Demo ? tr("the demo clip") : QFileInfo(path).fileName();
    emit started(kind == Kind::Reanalyse ? tr("Re-analysing %1…").arg(name)
            : kind == Kind::Demo         ? tr("Generating the demo clip…")
                                         : tr("Opening %1…").arg(name));
}

void ClipSession::apply(const Job& job, Result r)
{
    const bool reanalysis = job.kind == Kind::Reanalyse;
    if (r.cancelled) {
        emit cancelled();
        return;
    }
    if (!r.error.isEmpty()) {
        emit failed(r.error, reanalysis, job.path);
        return;
    }
    if (reanalysis) {
        if (m_document->sharedClip() != r.clip)
            return; // another clip was shown meanwhile
        m_document->setAnalysis(r.analysis);
        emit reanalysed(r.milliseconds);
        return;
    }
    // Edits made while the clip loaded belong to the clip shown: store or confirm them first.
    // The guard may ask (a nested event loop): a job started meanwhile wins.
    const int id = m_lastId;
    if (m_guard && hasClip() && !m_guard()) {
        emit cancelled();
        return;
    }
    if (id != m_lastId)
        return;
    // The stored edits are read now, not by the worker: a re-opened clip gets the last save.
    QString problem;
    const ClipRef ref { job.kind == Kind::Demo ? std::string() : job.path.toStdString(),
        job.libraryId, job.asfPath.toStdString() };
    KeyposeEdits edits = m_store->open(ref, &problem);
    m_clipPath = job.path;
    m_asfPath = job.asfPath;
    if (job.ownParams) {
        m_params = job.params;
        emit paramsChanged();
    }
    m_document->reset(r.clip, r.drawClip, r.analysis, std::move(edits));
    emit opened(r.milliseconds, problem);
}

} // namespace keypose::ui
