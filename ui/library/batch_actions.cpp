#include "ui/library/batch_actions.h"

#include <algorithm>

#include "core/io/clip_export.h"
#include "core/kinematics/upright.h"
#include "ui/export/thumbnail_renderer.h"
#include "ui/models/keypose_document.h"
#include "ui/models/keypose_list_export.h"
#include "ui/render/gl_format.h"

#include <QAction>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QMenu>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QProgressBar>
#include <QPushButton>
#include <QSaveFile>
#include <QTimer>
#include <filesystem>
#include <set>

namespace keypose::ui {

namespace {

QString kindVerb(BatchKind kind)
{
    switch (kind) {
    case BatchKind::Thumbnails:
        return BatchRunner::tr("Exporting thumbnails");
    case BatchKind::ContactSheets:
        return BatchRunner::tr("Exporting contact sheets");
    case BatchKind::KeyposesJson:
        return BatchRunner::tr("Exporting keyposes (JSON)");
    case BatchKind::KeyposesCsv:
        return BatchRunner::tr("Exporting keyposes (CSV)");
    case BatchKind::Bvh:
        return BatchRunner::tr("Exporting as BVH");
    case BatchKind::Keyframes:
        return BatchRunner::tr("Exporting keyframes (BVH)");
    }
    return {};
}

bool needsPictures(BatchKind kind)
{
    return kind == BatchKind::Thumbnails || kind == BatchKind::ContactSheets;
}

void writeText(const QString& path, const QString& text)
{
    QDir().mkpath(QFileInfo(path).absolutePath());
    QSaveFile file(path); // temp file + rename: a killed batch leaves no half-written list
    const QByteArray bytes = text.toUtf8();
    if (!file.open(QIODevice::WriteOnly) || file.write(bytes) != bytes.size() || !file.commit())
        throw std::runtime_error(
            QStringLiteral("cannot write %1: %2").arg(path, file.errorString()).toStdString());
}

// Is `folder` the library root or under it (symbolic links resolved as far as they exist)?
bool folderInside(const QString& folder, const std::string& root)
{
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path f = fs::weakly_canonical(fs::absolute(QFile::encodeName(folder).toStdString()), ec);
    const fs::path r = fs::weakly_canonical(fs::absolute(root), ec);
    const fs::path rel = f.lexically_relative(r);
    return !rel.empty() && *rel.begin() != "..";
}

} // namespace

QString BatchReport::summary() const
{
    const QLocale locale;
    if (!error.isEmpty())
        return BatchRunner::tr("Nothing exported: %1").arg(error);
    if (cancelled)
        return BatchRunner::tr("Cancelled: %1 of %2 clips done")
            .arg(locale.toString(done), locale.toString(total));
    if (!failures.isEmpty())
        return BatchRunner::tr("%1 of %2 failed: %3")
            .arg(locale.toString(int(failures.size())), locale.toString(total),
                failures.join(QStringLiteral("; ")));
    return total == 1 ? BatchRunner::tr("1 clip done")
                      : BatchRunner::tr("%1 clips done").arg(locale.toString(total));
}

QString batchOutputBase(const QString& folder, const std::string& relPath)
{
    namespace fs = std::filesystem;
    // As `keypose-cli thumbnails --library`: a stored path must stay inside the output folder.
    const std::string rel = fs::path(relPath).replace_extension().generic_string();
    if (rel.empty() || !library::insideRoot(folder.toStdString(), rel, false))
        throw library::LibraryError("its stored path leads outside the output folder");
    return QDir(folder).filePath(QString::fromStdString(rel));
}

QString clipPathsText(const library::Library& lib, const std::vector<library::ClipRow>& clips)
{
    QStringList lines;
    for (const library::ClipRow& row : clips) {
        const std::string path = lib.absolutePath(row);
        if (!path.empty())
            lines << QString::fromStdString(path);
    }
    return lines.join(QLatin1Char('\n'));
}

QList<QUrl> revealUrls(const library::Library& lib, const std::vector<library::ClipRow>& clips)
{
    QList<QUrl> urls;
    std::set<QString> seen;
    for (const library::ClipRow& row : clips) {
        const std::string path = lib.absolutePath(row);
        if (path.empty())
            continue;
        const QString folder = QFileInfo(QString::fromStdString(path)).absolutePath();
        if (seen.insert(folder).second)
            urls << QUrl::fromLocalFile(folder);
    }
    return urls;
}

// ---- the runner ----

struct BatchRunner::Job {
    library::Location where;
    std::vector<library::ClipRow> clips;
    BatchOptions options;
    std::unique_ptr<library::Library> lib; // opened where the clips are read
    std::unique_ptr<ThumbnailRenderer> renderer; // made where it draws
    QOffscreenSurface* surface = nullptr; // threaded: made on the GUI thread
    size_t next = 0;

    void prepare()
    {
        lib = library::Library::open(where.root, where.dbDir);
        if (needsPictures(options.kind))
            renderer = surface ? std::make_unique<ThumbnailRenderer>(surface)
                               : std::make_unique<ThumbnailRenderer>();
    }

    // One clip's files; throws on failure.
    QStringList run(const library::ClipRow& row)
    {
        if (row.missing)
            throw std::runtime_error("the file is missing");
        if (!row.analysed)
            throw std::runtime_error(row.problem.empty() ? "not analysed yet" : row.problem);
        const QString base = batchOutputBase(options.folder, row.relPath);
        if (options.kind == BatchKind::Bvh || options.kind == BatchKind::Keyframes) {
            // As `keypose-cli export`: the clip as read (not the upright drawn copy), atomic,
            // its own file refused; the keyposes the tiles show.
            const Clip clip = lib->load(row.id);
            ExportOptions o;
            if (options.kind == BatchKind::Keyframes) {
                if (row.keyposes.empty())
                    throw std::runtime_error("no keyposes to export as keyframes");
                o.motion = ExportMotion::Keyframes;
                o.keyposes = row.keyposes;
            }
            const QString path = base
                + (options.kind == BatchKind::Keyframes ? QStringLiteral("_keyframes.bvh")
                                                        : QStringLiteral(".bvh"));
            QDir().mkpath(QFileInfo(path).absolutePath());
            exportBvh(clip, QFile::encodeName(path).toStdString(), o);
            return { path };
        }
        if (needsPictures(options.kind)) {
            // Library::load checks the file (inside the library, regular); the same clip and
            // keyposes as `keypose-cli thumbnails --library`.
            const Clip clip = uprightForDrawing(lib->load(row.id));
            ThumbnailOptions o;
            o.size = options.size;
            if (options.kind == BatchKind::Thumbnails)
                return exportThumbnails(*renderer, clip, row.keyposes, base, o, false);
            if (row.keyposes.empty())
                throw std::runtime_error("no keyposes to draw");
            // A sheet alone: drawn with its pictures in a scratch folder, then moved beside.
            const QString scratch = base + QStringLiteral(".sheet-tmp");
            QDir(scratch).removeRecursively();
            QStringList files;
            try {
                files = exportThumbnails(*renderer, clip, row.keyposes, scratch, o, true);
            } catch (...) {
                QDir(scratch).removeRecursively();
                throw;
            }
            const QString sheet = base + QStringLiteral("_sheet.png");
            QFile::remove(sheet);
            const bool moved = QFile::rename(files.last(), sheet);
            QDir(scratch).removeRecursively();
            if (!moved)
                throw std::runtime_error("cannot write " + sheet.toStdString());
            return { sheet };
        }
        // The clip window's keypose list: the cached analysis with the library's edits.
        const std::optional<Analysis> analysis = lib->analysis(row.id);
        if (!analysis)
            throw std::runtime_error("no analysis stored");
        KeyposeDocument document;
        document.reset(std::make_shared<const Analysis>(*analysis), lib->edits(row.id));
        const bool json = options.kind == BatchKind::KeyposesJson;
        const QString path
            = base + (json ? QStringLiteral("_keyposes.json") : QStringLiteral("_keyposes.csv"));
        writeText(path, json ? keyposeListJson(document) : keyposeListCsv(document));
        return { path };
    }
};

BatchRunner::BatchRunner(QObject* parent)
    : QObject(parent)
{
}

BatchRunner::~BatchRunner()
{
    m_cancel = true;
    if (m_thread.joinable())
        m_thread.join();
}

bool BatchRunner::start(const library::Location& where, std::vector<library::ClipRow> clips,
    const BatchOptions& options)
{
    if (m_running || clips.empty())
        return false;
    if (m_thread.joinable())
        m_thread.join();
    m_cancel = false;
    m_running = true;
    m_report = BatchReport {};
    m_report.kind = options.kind;
    m_report.total = int(clips.size());
    m_job = std::make_unique<Job>();
    m_job->where = where;
    m_job->clips = std::move(clips);
    m_job->options = options;
    if ((options.kind == BatchKind::Bvh || options.kind == BatchKind::Keyframes)
        && folderInside(options.folder, where.root)) {
        // Exports written into the library would be indexed as clips (and could take a clip's
        // name): refused before anything is written.
        m_report.error = tr("choose a folder outside the library for BVH files (%1 is inside it)")
                             .arg(options.folder);
        QTimer::singleShot(0, this, &BatchRunner::finish);
        return true;
    }
    if (!QDir().mkpath(options.folder)) {
        m_report.error = tr("cannot create the folder %1").arg(options.folder);
        QTimer::singleShot(0, this, &BatchRunner::finish);
        return true;
    }
    const bool threaded = QOpenGLContext::supportsThreadedOpenGL();
    if (!threaded) {
        QTimer::singleShot(0, this, &BatchRunner::stepInline);
        return true;
    }
    if (needsPictures(options.kind)) {
        // Qt's rule: an offscreen surface is made (and released) on the GUI thread.
        m_surface = std::make_unique<QOffscreenSurface>();
        m_surface->setFormat(surfaceFormat());
        m_surface->create();
        m_job->surface = m_surface.get();
    }
    m_thread = std::thread([this] {
        Job& job = *m_job;
        BatchReport& r = m_report; // the GUI thread reads it only after finished()
        try {
            job.prepare();
        } catch (const std::exception& e) {
            r.error = QString::fromUtf8(e.what());
            r.done = 0;
            QMetaObject::invokeMethod(this, &BatchRunner::finish, Qt::QueuedConnection);
            return;
        }
        for (const library::ClipRow& row : job.clips) {
            if (m_cancel) {
                r.cancelled = true;
                break;
            }
            emit progress(r.done, r.total, QString::fromStdString(row.relPath));
            try {
                r.written += job.run(row);
            } catch (const std::exception& e) {
                r.failures << QStringLiteral("%1: %2").arg(
                    QString::fromStdString(row.relPath), QString::fromUtf8(e.what()));
            }
            ++r.done;
        }
        if (m_cancel && r.done < r.total)
            r.cancelled = true;
        job.renderer.reset(); // its context belongs to this thread
        job.lib.reset();
        QMetaObject::invokeMethod(this, &BatchRunner::finish, Qt::QueuedConnection);
    });
    return true;
}

void BatchRunner::stepInline()
{
    Job& job = *m_job;
    BatchReport& r = m_report;
    try {
        if (!job.lib)
            job.prepare();
    } catch (const std::exception& e) {
        r.error = QString::fromUtf8(e.what());
        finish();
        return;
    }
    if (m_cancel || job.next >= job.clips.size()) {
        r.cancelled = r.done < r.total;
        finish();
        return;
    }
    const library::ClipRow& row = job.clips[job.next++];
    emit progress(r.done, r.total, QString::fromStdString(row.relPath));
    try {
        r.written += job.run(row);
    } catch (const std::exception& e) {
        r.failures << QStringLiteral("%1: %2").arg(
            QString::fromStdString(row.relPath), QString::fromUtf8(e.what()));
    }
    ++r.done;
    QTimer::singleShot(0, this, &BatchRunner::stepInline);
}

void BatchRunner::finish()
{
    if (m_thread.joinable())
        m_thread.join();
    m_job.reset();
    m_surface.reset();
    m_running = false;
    emit finished();
}

// ---- the status bar's progress ----

BatchProgressWidget::BatchProgressWidget(QWidget* parent)
    : ProgressStrip(QStringLiteral("batchProgress"), QStringLiteral("cancelBatch"), parent)
{
}

void BatchProgressWidget::setProgress(BatchKind kind, int done, int total, const QString& clip)
{
    const QLocale locale;
    QString text
        = tr("%1 %2 / %3").arg(kindVerb(kind), locale.toString(done), locale.toString(total));
    if (!clip.isEmpty())
        text += QStringLiteral(" · ") + clip;
    setState(done, total, text);
}

// ---- menu ----

void addBatchMenu(QMenu& menu, int count, const BatchActions& actions)
{
    const QString n = count == 1 ? BatchRunner::tr("1 clip")
                                 : BatchRunner::tr("%1 clips").arg(QLocale().toString(count));
    auto add = [&](const QString& text, const char* name, std::function<void()> f) {
        QAction* a = menu.addAction(text.arg(n));
        a->setObjectName(QLatin1String(name));
        a->setEnabled(count > 0);
        QObject::connect(a, &QAction::triggered, a, [f = std::move(f)] { f(); });
        return a;
    };
    auto run = [&](BatchKind k) { return [r = actions.run, k] { r(k); }; };
    add(BatchRunner::tr("Export Keypose Thumbnails of %1…"), "actionBatchThumbnails",
        run(BatchKind::Thumbnails));
    add(BatchRunner::tr("Export Contact Sheets of %1…"), "actionBatchSheets",
        run(BatchKind::ContactSheets));
    add(BatchRunner::tr("Export Keyposes of %1 as JSON…"), "actionBatchJson",
        run(BatchKind::KeyposesJson));
    add(BatchRunner::tr("Export Keyposes of %1 as CSV…"), "actionBatchCsv",
        run(BatchKind::KeyposesCsv));
    add(BatchRunner::tr("Export %1 as BVH…"), "actionBatchBvh", run(BatchKind::Bvh));
    add(BatchRunner::tr("Export Keyposes of %1 as Keyframes (BVH)…"), "actionBatchKeyframes",
        run(BatchKind::Keyframes));
    menu.addSeparator();
    add(BatchRunner::tr("Copy Paths of %1"), "actionCopyPaths", actions.copyPaths);
    add(BatchRunner::tr("Reveal %1 in File Manager"), "actionReveal", actions.reveal);
    if (actions.reanalyse) {
        menu.addSeparator();
        add(BatchRunner::tr("Re-analyse %1 with Parameters…"), "actionBatchReanalyse",
            actions.reanalyse);
    }
}

std::vector<std::pair<std::string, std::string>> paramChanges(
    const Params& before, const Params& after)
{
    const auto a = before.list();
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& [name, value] : after.list()) {
        const auto was = std::find_if(
            a.begin(), a.end(), [&](const auto& p) { return p.first == name; });
        if (was == a.end() || was->second != value)
            out.emplace_back(name, value);
    }
    return out;
}

} // namespace keypose::ui
