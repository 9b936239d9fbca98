#include "ui/session/clip_document.h"

#include "core/formats/reader_registry.h"
#include "core/model/error.h"
#include "ui/commands/keypose_commands.h"
#include "ui/commands/truth_commands.h"
#include "ui/models/keypose_document.h"
#include "ui/models/keypose_list_export.h"
#include "ui/session/clip_session.h"
#include "ui/session/annotation_store.h"
#include "ui/session/playback_controller.h"
#include "ui/views/method_overlay.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/export/thumbnail_renderer.h"
#endif

#include <QDir>
#include <QFileInfo>
#include <QFutureWatcher>
#include <QPromise>
#include <QSaveFile>
#include <QUndoStack>
#include <algorithm>

namespace keypose::ui {

namespace {

// Who marks the ground truth here (its made_by): the login name.
QString userName()
{
    QString name = qEnvironmentVariable("USER");
    if (name.isEmpty())
        name = qEnvironmentVariable("USERNAME");
    return name.isEmpty() ? QStringLiteral("a Keypose user") : name;
}

} // namespace

ClipDocument::ClipDocument(QObject* parent)
    : QObject(parent)
    , m_document(new KeyposeDocument(this))
    , m_annotations(new AnnotationStore(m_document, this))
    , m_session(new ClipSession(m_document, m_annotations, this))
    , m_playback(new PlaybackController(m_document, this))
    , m_methodOverlay(new MethodOverlay(m_document, this))
{
    connect(m_document, &KeyposeDocument::clipChanged, this, [this] { m_discarded.reset(); });
    connect(m_methodOverlay, &MethodOverlay::failed, this, [this](const QString& error) {
        emit statusMessage(tr("%1 failed: %2").arg(m_methodOverlay->method(), error), 8000);
    });
    connect(m_annotations, &AnnotationStore::saveFailed, this,
        [this](AnnotationKind kind, const QString& error) {
            if (kind == AnnotationKind::Truth)
                emit statusMessage(tr("Ground truth not saved: %1").arg(error), 8000);
        });
    connect(m_annotations, &AnnotationStore::saved, this,
        [this](AnnotationKind kind, const QString& location) {
            if (kind == AnnotationKind::Truth && m_annotations->isFallback(kind)
                && !m_truthFallbackSaid) {
                m_truthFallbackSaid = true;
                emit statusMessage(
                    tr("The clip's folder is read-only: ground truth is kept in %1")
                        .arg(QDir::toNativeSeparators(location)),
                    8000);
            }
        });
    // A clip about to replace the one shown: the edits made meanwhile are stored or confirmed.
    m_session->setReplaceGuard([this] { return confirmDiscardEdits(); });
    connect(m_session, &ClipSession::opened, this, &ClipDocument::onOpened);
    connect(m_session, &ClipSession::reanalysed, this, [this](double ms) {
        emit statusMessage(tr("Re-analysed in %1 ms").arg(ms, 0, 'f', 0), 4000);
        emit reanalysed();
        emit clipReady();
    });
    connect(m_session, &ClipSession::failed, this,
        [this](const QString& message, bool reanalysis, const QString& path) {
            // The parser's message as is (file:line:column: error: ...); what was open
            // stays open.
            const QString name = path.isEmpty() ? tr("the demo clip") : QFileInfo(path).fileName();
            emit notice(reanalysis ? tr("Could not re-analyse") : tr("Could not open %1").arg(name),
                message, true);
            emit loadFailed(message);
        });
}

ClipDocument::~ClipDocument()
{
    // Views borrowing the clip let go first. Then the jobs stop (waiting for them) and a queued
    // edit is stored while the KeyposeDocument is still there. An export stops at its next
    // picture; its thread is waited for (it reads the clip and calls this document).
    emit closing();
    stopExport();
    delete m_session;
    delete m_annotations;
    delete m_methodOverlay; // waits for a running comparison
    m_document->undoStack()->disconnect(this);
    m_document->disconnect(this);
}

// ---------------------------------------------------------------------------------------------
// Opening

void ClipDocument::openClip(const QString& path, const QString& asfPath)
{
    openWith(
        path, asfPath, [this](const QString& p, const QString& asf) { m_session->open(p, asf); });
}

void ClipDocument::openClip(const QString& path, const Params& params,
    std::function<std::shared_ptr<const Analysis>()> stored, std::optional<std::int64_t> libraryId)
{
    openWith(path, {}, [&](const QString& p, const QString& asf) {
        m_session->open(p, asf, params, std::move(stored), libraryId);
    });
}

void ClipDocument::openWith(const QString& path, const QString& asfPath,
    const std::function<void(const QString&, const QString&)>& open)
{
    if (!confirmDiscardEdits())
        return;
    QString asf = asfPath;
    if (asf.isEmpty()) {
        // The files the format reads besides the clip (reader registry): an .amc's .asf.
        try {
            const std::vector<std::string> companions = companionFiles(path.toStdString());
            if (!companions.empty())
                asf = QString::fromStdString(companions.front());
        } catch (const ParseError& e) {
            if (!m_interactive || !m_dialogs.findSkeleton) {
                emit notice(tr("Could not open clip"), QString::fromStdString(e.what()), true);
                return;
            }
            asf = m_dialogs.findSkeleton(path);
            if (asf.isEmpty())
                return;
        }
    }
    open(path, asf);
}

void ClipDocument::openDemo()
{
    if (confirmDiscardEdits())
        m_session->openDemo();
}

void ClipDocument::onOpened(double milliseconds, const QString& editsProblem)
{
    const Analysis* a = m_document->analysis();
    m_playback->resetForNewClip();
    emit clipOpened();
    m_playback->seekFrame(a->firstFrame);
    // The clip's stored ground truth, read on the UI thread with its edits
    // (AnnotationStore::open).
    const QString truthProblem = m_annotations->readProblem(AnnotationKind::Truth);
    m_truthFallbackSaid = false;
    m_document->setTruth(m_annotations->storedTruth());
    emit statusMessage(tr("Opened %1 in %2 ms")
                           .arg(QString::fromStdString(m_document->clip()->name()))
                           .arg(milliseconds, 0, 'f', 0),
        5000);
    if (m_annotations->isFallback(AnnotationKind::Edits))
        emit statusMessage(tr("The clip's folder is read-only: edits are kept in %1")
                               .arg(QDir::toNativeSeparators(
                                   m_annotations->location(AnnotationKind::Edits))),
            8000);
    if (!editsProblem.isEmpty())
        emit notice(tr("Edits not read"),
            tr("The saved edits for this clip could not be read and were ignored; "
               "the file will be replaced on the next edit.\n\n%1")
                .arg(editsProblem),
            false);
    if (!truthProblem.isEmpty())
        emit notice(tr("Ground truth not read"),
            tr("The clip's ground truth could not be read and was ignored; it will be "
               "replaced on the next mark.\n\n%1")
                .arg(truthProblem),
            false);
    emit clipReady();
}

DiscardAnswer ClipDocument::ask(const QString& clipName, const QString& why)
{
    if (m_prompt)
        return m_prompt(clipName, why);
    if (!m_interactive || !m_dialogs.discard)
        return DiscardAnswer::Discard;
    return m_dialogs.discard(clipName, why);
}

bool ClipDocument::confirmDiscardEdits()
{
    // The ground truth is written first; a truth that cannot be written is said in the status
    // bar and, like the edits' failure, never blocks behind a dialog of its own.
    constexpr AnnotationKind edits = AnnotationKind::Edits, truth = AnnotationKind::Truth;
    if (m_document->clip() && !m_annotations->flush(truth) && !m_annotations->clip().isDemo())
        emit statusMessage(tr("Ground truth of %1 not saved: %2")
                               .arg(QString::fromStdString(m_document->clip()->name()),
                                   m_annotations->lastError(truth)),
            8000);
    if (!m_document->clip() || m_annotations->flush(edits))
        return true; // nothing open, or everything stored now
    if (m_discarded && *m_discarded == m_document->edits())
        return true;
    switch (ask(QString::fromStdString(m_document->clip()->name()),
        m_annotations->lastError(edits))) {
    case DiscardAnswer::Discard:
        m_discarded = m_document->edits();
        return true;
    case DiscardAnswer::Cancel:
        return false;
    case DiscardAnswer::Save:
        break;
    }
    if (m_annotations->save(edits))
        return true;
    if (!m_interactive || !m_dialogs.saveEditsAs)
        return false;
    // The usual place cannot take them (or there is none, for the demo clip): ask where.
    const QString start = m_annotations->location(edits).isEmpty()
        ? QDir::homePath() + "/demo.keypose.json"
        : m_annotations->location(edits);
    const QString path = m_dialogs.saveEditsAs(start);
    if (path.isEmpty())
        return false;
    try {
        m_annotations->saveCopy(path);
        return true;
    } catch (const std::exception& e) {
        emit notice(tr("Edits not saved"), tr("Could not write %1: %2").arg(path, e.what()), true);
        return false;
    }
}

// ---------------------------------------------------------------------------------------------
// Edits and ground truth

void ClipDocument::resetEdits()
{
    if (!m_document->edits().empty())
        m_document->undoStack()->push(new ResetEditsCommand(m_document));
}

void ClipDocument::toggleTruthAt(int frame, const std::string& category)
{
    const Clip* clip = m_document->clip();
    if (!m_document->analysis() || !clip)
        return;
    GroundTruth fresh;
    fresh.clip = clip->name();
    fresh.category = category;
    fresh.madeBy = userName().toStdString();
    fresh.method = "marked by hand in the Keypose clip view";
    m_document->undoStack()->push(
        new SetTruthFrameCommand(m_document, frame, !m_document->isTruthFrame(frame), fresh));
}

void ClipDocument::moveTruth(int from, int to)
{
    if (m_document->isTruthFrame(from) && !m_document->isTruthFrame(to))
        m_document->undoStack()->push(new MoveTruthFrameCommand(m_document, from, to));
}

std::optional<Score> ClipDocument::truthScore() const
{
    const std::optional<GroundTruth>& truth = m_document->truth();
    if (!truth || !m_document->analysis() || truth->frames.empty())
        return std::nullopt;
    try {
        return scoreKeyposes(m_document->keyposes(), truth->frames, truth->scoreOptions());
    } catch (const AnalysisError&) {
        return std::nullopt; // one mark and no tolerance: nothing to measure the distance by
    }
}

// ---------------------------------------------------------------------------------------------
// Export

// What one export writes, read off the document when it starts.
struct ClipDocument::ExportPlan {
    std::shared_ptr<const Clip> clip; // the upright clip, as the views draw it
    std::vector<int> frames;
    QString dir;
    bool thumbnails = false, sheet = false;
#ifdef KEYPOSE_HAVE_RENDER
    ThumbnailOptions options;
#endif
    std::vector<std::pair<QString, QString>> lists; // file name, contents (JSON, CSV)
};

namespace {

QStringList writeLists(const QString& folder, const std::vector<std::pair<QString, QString>>& lists)
{
    const QDir dir(folder);
    QStringList written;
    for (const auto& [name, text] : lists) {
        QSaveFile file(dir.filePath(name));
        const QByteArray bytes = text.toUtf8();
        if (!file.open(QIODevice::WriteOnly) || file.write(bytes) != bytes.size() || !file.commit())
            throw std::runtime_error(ClipDocument::tr("Cannot write %1: %2")
                                         .arg(dir.filePath(name), file.errorString())
                                         .toStdString());
        written << dir.filePath(name);
    }
    return written;
}

} // namespace

ClipDocument::ExportPlan ClipDocument::planExport(
    const ExportSettings& settings, const ExportCamera& camera) const
{
    ExportPlan plan;
    plan.clip = m_document->sharedDrawClip();
    if (!plan.clip || !m_document->analysis())
        throw std::runtime_error(tr("No clip is open").toStdString());
    if (!QDir(settings.dir).mkpath(QStringLiteral(".")))
        throw std::runtime_error(tr("Cannot create the folder %1").arg(settings.dir).toStdString());
    plan.dir = settings.dir;
    plan.frames = m_document->keyposes();
    plan.thumbnails = settings.thumbnails && !plan.frames.empty();
    plan.sheet = settings.sheet;
#ifdef KEYPOSE_HAVE_RENDER
    plan.options.size = settings.size;
    plan.options.transparent = settings.transparent;
    plan.options.background = settings.background;
    plan.options.sideView = settings.sideView || !camera.valid;
    if (!plan.options.sideView) {
        std::copy(camera.viewMatrix, camera.viewMatrix + 16, plan.options.viewMatrix);
        plan.options.fovYDegrees = camera.fovYDegrees;
    }
#else
    Q_UNUSED(camera);
    if (settings.thumbnails)
        throw std::runtime_error(
            tr("Thumbnails need the 3-D renderer, not in this build").toStdString());
#endif
    const QString base = QFileInfo(QString::fromStdString(plan.clip->name())).completeBaseName();
    if (settings.json)
        plan.lists.emplace_back(
            base + QStringLiteral("_keyposes.json"), keyposeListJson(*m_document));
    if (settings.csv)
        plan.lists.emplace_back(
            base + QStringLiteral("_keyposes.csv"), keyposeListCsv(*m_document));
    return plan;
}

QStringList ClipDocument::exportKeyposes(const ExportSettings& settings, const ExportCamera& camera)
{
    const ExportPlan plan = planExport(settings, camera);
    QStringList written;
#ifdef KEYPOSE_HAVE_RENDER
    if (plan.thumbnails)
        written = exportThumbnails(*plan.clip, plan.frames, plan.dir, plan.options, plan.sheet);
#endif
    return written + writeLists(plan.dir, plan.lists);
}

void ClipDocument::startExport(const ExportSettings& settings, const ExportCamera& camera)
{
    if (isExporting())
        throw std::runtime_error(tr("An export is already running").toStdString());
    auto plan = std::make_shared<const ExportPlan>(planExport(settings, camera));
    QFuture<QStringList> pictures;
#ifdef KEYPOSE_HAVE_RENDER
    if (plan->thumbnails) {
        // Runs on the export's thread; queued to this document, which outlives the export (the
        // destructor waits for it).
        auto progress = [this](int done, int total) {
            QMetaObject::invokeMethod(
                this, [this, done, total] { emit exportProgress(done, total); },
                Qt::QueuedConnection);
            return true;
        };
        pictures = exportThumbnailsInBackground(
            plan->clip, plan->frames, plan->dir, plan->options, plan->sheet, progress);
    }
#endif
    if (!pictures.isValid()) {
        QPromise<QStringList> none; // no pictures: only the lists, written when it "ends"
        pictures = none.future();
        none.start();
        none.addResult(QStringList());
        none.finish();
    }
    m_export = pictures;
    m_exportCancelled = false;
    auto* watcher = new QFutureWatcher<QStringList>(this);
    m_exportWatcher = watcher;
    connect(watcher, &QFutureWatcher<QStringList>::finished, this, [this, watcher, plan] {
        watcher->deleteLater();
        m_exportWatcher = nullptr;
        QFuture<QStringList> done = std::exchange(m_export, {});
        QStringList written;
        QString error;
        const bool cancelled = m_exportCancelled;
        try {
            done.waitForFinished(); // rethrows the export's exception
            if (!cancelled && done.resultCount() > 0) {
                written = done.result();
                written += writeLists(plan->dir, plan->lists);
            }
        } catch (const std::exception& e) {
            if (!cancelled)
                error = QString::fromStdString(e.what());
        }
        emit exportFinished(written, error, cancelled);
    });
    watcher->setFuture(pictures);
}

void ClipDocument::cancelExport()
{
    if (!isExporting())
        return;
    m_exportCancelled = true;
    m_export.cancel();
}

void ClipDocument::stopExport()
{
    if (!isExporting())
        return;
    cancelExport();
    try {
        m_export.waitForFinished();
    } catch (...) {
        // the cancelled export's own exception: nothing to report while closing
    }
}

} // namespace keypose::ui
