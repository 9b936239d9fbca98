#include "ui/session/truth_store.h"

#include "core/model/error.h"
#include "ui/models/keypose_document.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>
#include <QUndoStack>
#include <stdexcept>

namespace keypose::ui {

namespace {

QString defaultRoot(QString root)
{
    return root.isEmpty()
        ? QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/truth"
        : root;
}

// Why `truth` cannot be stored as the format says (docs/formats.md), or empty.
QString unstorable(const GroundTruth& truth)
{
    if (!truth.tolerance && truth.frames.size() < 2)
        return QObject::tr("two or more marks are needed (one mark cannot be scored)");
    if (truth.span && !truth.frames.empty()
        && (truth.frames.front() < truth.span->first || truth.frames.back() > truth.span->last))
        return QObject::tr("a mark lies outside the scored span %1–%2")
            .arg(truth.span->first)
            .arg(truth.span->last);
    try {
        truthFromJsonText(truthToJsonText(truth), "ground truth");
    } catch (const ParseError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

} // namespace

bool sameTruth(const std::optional<GroundTruth>& a, const std::optional<GroundTruth>& b)
{
    if (!a || !b)
        return a.has_value() == b.has_value();
    const auto spanOf = [](const GroundTruth& t) {
        return t.span ? std::optional(std::pair(t.span->first, t.span->last)) : std::nullopt;
    };
    return a->clip == b->clip && a->category == b->category && a->frames == b->frames
        && spanOf(*a) == spanOf(*b) && a->tolerance == b->tolerance && a->madeBy == b->madeBy
        && a->method == b->method;
}

TruthFileBackend::TruthFileBackend(QString perUserRoot, SidecarBackend::FolderProbe writable)
    : m_root(defaultRoot(std::move(perUserRoot)))
    , m_paths(m_root, std::move(writable))
{
}

QString TruthFileBackend::besidePath(const QString& clipPath) const
{
    return QString::fromStdString(truthPathFor(clipPath.toStdString()));
}

QString TruthFileBackend::perUserPath(const QString& clipPath) const
{
    // The edits' per-user name (clip name + hash of the absolute path), with the truth suffix.
    QString path = m_paths.perUserPath(clipPath);
    path.chop(QStringLiteral(".keypose.json").size());
    return path + QStringLiteral(".truth.json");
}

bool TruthFileBackend::isFallback(const QString& clipPath) const
{
    return m_paths.isFallback(clipPath);
}

QString TruthFileBackend::location(const QString& clipPath) const
{
    return isFallback(clipPath) ? perUserPath(clipPath) : besidePath(clipPath);
}

std::optional<GroundTruth> TruthFileBackend::load(const QString& clipPath) const
{
    QString path = location(clipPath);
    if (!QFileInfo::exists(path) && isFallback(clipPath))
        path = besidePath(clipPath); // shipped with a read-only clip
    if (!QFileInfo::exists(path))
        return std::nullopt;
    return loadTruth(path.toStdString());
}

void TruthFileBackend::save(const QString& clipPath, const std::optional<GroundTruth>& base,
                            const std::optional<GroundTruth>& local)
{
    const QString path = location(clipPath);
    // The file as it is now: another window or a script may have marked frames since.
    std::optional<GroundTruth> now = base;
    try {
        now = load(clipPath);
    } catch (const std::exception&) { // no longer parses: replaced by this writer's truth
    }
    const std::optional<GroundTruth> truth = mergeTruth(base, local, now);
    if (truth) {
        if (const QString why = unstorable(*truth); !why.isEmpty())
            throw std::runtime_error(why.toStdString());
    }
    if (!truth) {
        if (QFileInfo::exists(path) && !QFile::remove(path))
            throw std::runtime_error(QObject::tr("cannot remove %1").arg(path).toStdString());
        if (isFallback(clipPath) && QFileInfo::exists(besidePath(clipPath)))
            throw std::runtime_error(
                QObject::tr("the ground truth shipped beside the clip (%1) is read-only; "
                            "a clip with no marks cannot be stored over it")
                    .arg(besidePath(clipPath))
                    .toStdString());
        return;
    }
    if (isFallback(clipPath) && !QDir().mkpath(m_root))
        throw std::runtime_error(QObject::tr("cannot create %1").arg(m_root).toStdString());
    if (!QFileInfo(QFileInfo(path).absolutePath()).isWritable())
        throw std::runtime_error(QObject::tr("the folder %1 is read-only")
                                     .arg(QFileInfo(path).absolutePath())
                                     .toStdString());
    saveTruth(path.toStdString(), *truth); // temp file + rename: atomic
}

TruthStore::TruthStore(KeyposeDocument* document, QObject* parent)
    : QObject(parent)
    , m_document(document)
    , m_backend(std::make_unique<TruthFileBackend>())
{
    // As EditsStore: queued after the stack's index changed, never inside a command.
    m_pending.setSingleShot(true);
    m_pending.setInterval(0);
    connect(&m_pending, &QTimer::timeout, this, [this] {
        if (hasUnsavedTruth() && !m_clipPath.isEmpty())
            save();
        else
            emit stateChanged();
    });
    connect(document->undoStack(), &QUndoStack::indexChanged, &m_pending,
        qOverload<>(&QTimer::start));
}

TruthStore::~TruthStore()
{
    if (m_pending.isActive() && !m_clipPath.isEmpty() && hasUnsavedTruth()
        && (!m_document->truth() || unstorable(*m_document->truth()).isEmpty())) {
        try {
            m_backend->save(m_clipPath, m_stored, m_document->truth());
        } catch (const std::exception&) {
            // Nowhere left to say it.
        }
    }
}

void TruthStore::setBackend(std::unique_ptr<TruthBackend> backend)
{
    m_backend = std::move(backend);
}

std::optional<GroundTruth> TruthStore::open(const QString& clipPath, QString* problem)
{
    m_pending.stop();
    m_clipPath = clipPath;
    m_error.clear();
    m_stored.reset();
    if (!clipPath.isEmpty()) {
        try {
            m_stored = m_backend->load(clipPath);
        } catch (const std::exception& e) {
            if (problem)
                *problem = QString::fromStdString(e.what());
        }
    }
    return m_stored;
}

QString TruthStore::location() const
{
    return m_clipPath.isEmpty() ? QString() : m_backend->location(m_clipPath);
}

bool TruthStore::isFallback() const
{
    return !m_clipPath.isEmpty() && m_backend->isFallback(m_clipPath);
}

bool TruthStore::hasUnsavedTruth() const
{
    return !sameTruth(m_document->truth(), m_stored);
}

bool TruthStore::flush()
{
    m_pending.stop();
    if (!hasUnsavedTruth())
        return true;
    return !m_clipPath.isEmpty() && save();
}

bool TruthStore::save()
{
    m_pending.stop();
    if (m_clipPath.isEmpty())
        return false;
    // No marks left: the clip has no ground truth (nothing to score against).
    std::optional<GroundTruth> truth = m_document->truth();
    if (truth && truth->frames.empty())
        truth.reset();
    QString error = truth ? unstorable(*truth) : QString();
    if (error.isEmpty()) {
        try {
            m_backend->save(m_clipPath, m_stored, truth);
        } catch (const std::exception& e) {
            error = QString::fromStdString(e.what());
        }
    }
    if (!error.isEmpty()) {
        m_error = error;
        emit saveFailed(m_error);
        emit stateChanged();
        return false;
    }
    m_stored = m_document->truth();
    m_error.clear();
    emit saved(location());
    emit stateChanged();
    return true;
}

bool TruthStore::mergeOutside()
{
    if (m_clipPath.isEmpty())
        return false;
    std::optional<GroundTruth> stored;
    try {
        stored = m_backend->load(m_clipPath);
    } catch (const std::exception&) {
        return false; // unreadable now: the next check tries again
    }
    if (sameTruth(stored, m_stored))
        return false;
    const std::optional<GroundTruth> local = m_document->truth();
    const std::optional<GroundTruth> merged = mergeTruth(m_stored, local, stored);
    m_stored = stored;
    const bool changed = !sameTruth(merged, local);
    if (changed)
        m_document->setTruth(merged);
    if (hasUnsavedTruth())
        m_pending.start(); // this window's own marks that are not stored yet
    emit stateChanged();
    return changed;
}

} // namespace keypose::ui
