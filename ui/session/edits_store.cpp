#include "ui/session/edits_store.h"

#include "ui/models/keypose_document.h"

#include <QCryptographicHash>
#include <QDir>
#include <QFileInfo>
#include <QSaveFile>
#include <QStandardPaths>
#include <QUndoStack>
#include <stdexcept>

namespace keypose::ui {

namespace {

void writeAtomically(const QString& path, const QByteArray& bytes)
{
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly) || file.write(bytes) != bytes.size() || !file.commit()) {
        QString error = file.errorString();
        const QFileInfo dir(QFileInfo(path).absolutePath());
        if (!dir.isWritable())
            error = QObject::tr("the folder %1 is read-only").arg(dir.absoluteFilePath());
        throw std::runtime_error(error.toStdString());
    }
}

} // namespace

SidecarBackend::SidecarBackend(QString perUserRoot, FolderProbe writable)
    : m_root(std::move(perUserRoot))
    , m_writable(std::move(writable))
{
    if (m_root.isEmpty())
        m_root = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/edits";
    if (!m_writable)
        m_writable = [](const QString& folder) { return QFileInfo(folder).isWritable(); };
}

QString SidecarBackend::besidePath(const QString& clipPath) const
{
    return QString::fromStdString(sidecarPath(clipPath.toStdString()));
}

QString SidecarBackend::perUserPath(const QString& clipPath) const
{
    // Keyed by the absolute path; the clip's name in front keeps the folder readable.
    const QString absolute = QFileInfo(clipPath).absoluteFilePath();
    const QByteArray hash
        = QCryptographicHash::hash(absolute.toUtf8(), QCryptographicHash::Sha1).toHex().left(16);
    return QDir(m_root).filePath(
        QFileInfo(clipPath).fileName() + "-" + QString::fromLatin1(hash) + ".keypose.json");
}

bool SidecarBackend::isFallback(const QString& clipPath) const
{
    return !m_writable(QFileInfo(clipPath).absolutePath());
}

QString SidecarBackend::location(const QString& clipPath) const
{
    return isFallback(clipPath) ? perUserPath(clipPath) : besidePath(clipPath);
}

KeyposeEdits SidecarBackend::load(const QString& clipPath) const
{
    QString path = location(clipPath);
    if (!QFileInfo::exists(path) && isFallback(clipPath))
        path = besidePath(clipPath); // shipped with a read-only clip
    return QFileInfo::exists(path) ? loadEdits(path.toStdString()) : KeyposeEdits {};
}

void SidecarBackend::save(
    const QString& clipPath, const std::string& clipName, const EditChanges& changes)
{
    const QString path = location(clipPath);
    if (isFallback(clipPath) && !QDir().mkpath(m_root))
        throw std::runtime_error(QObject::tr("cannot create %1").arg(m_root).toStdString());
    // The file as it is now (another window or a script may have written it since it was read):
    // only the changed frames are replaced. A file that no longer parses is replaced whole.
    KeyposeEdits edits;
    try {
        edits = load(clipPath);
    } catch (const std::exception&) {
    }
    applyChanges(edits, changes);
    writeAtomically(path, QByteArray::fromStdString(editsToJsonText(clipName, edits)));
}

EditsStore::EditsStore(KeyposeDocument* document, QObject* parent)
    : QObject(parent)
    , m_document(document)
    , m_backend(std::make_unique<SidecarBackend>())
{
    // Saving is queued after the stack's index changed: push() has returned, the clean index is
    // the current one, and nothing here runs inside a command.
    m_pending.setSingleShot(true);
    m_pending.setInterval(0);
    connect(&m_pending, &QTimer::timeout, this, [this] {
        if (hasUnsavedEdits() && !m_clipPath.isEmpty())
            save();
        else
            emit stateChanged();
    });
    connect(document->undoStack(), &QUndoStack::indexChanged, this, &EditsStore::schedule);
}

EditsStore::~EditsStore()
{
    // Last chance for an edit still queued (the window closes before the timer fired).
    if (m_pending.isActive() && !m_clipPath.isEmpty() && hasUnsavedEdits()) {
        try {
            m_backend->save(m_clipPath, m_clipName, editChanges(m_stored, m_document->edits()));
        } catch (const std::exception&) {
            // Nowhere left to say it; the close prompt already asked.
        }
    }
}

void EditsStore::setBackend(std::unique_ptr<EditsBackend> backend)
{
    m_backend = std::move(backend);
}

void EditsStore::schedule()
{
    m_pending.start();
}

KeyposeEdits EditsStore::open(
    const QString& clipPath, const std::string& clipName, QString* problem)
{
    m_pending.stop();
    m_clipPath = clipPath;
    m_clipName = clipName;
    m_error.clear();
    m_stored = {};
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

QString EditsStore::location() const
{
    return m_clipPath.isEmpty() ? QString() : m_backend->location(m_clipPath);
}

bool EditsStore::isFallback() const
{
    return !m_clipPath.isEmpty() && m_backend->isFallback(m_clipPath);
}

bool EditsStore::hasUnsavedEdits() const
{
    return m_document->edits() != m_stored;
}

bool EditsStore::flush()
{
    m_pending.stop();
    if (!hasUnsavedEdits())
        return true;
    return !m_clipPath.isEmpty() && save();
}

bool EditsStore::save()
{
    m_pending.stop();
    if (m_clipPath.isEmpty())
        return false;
    const KeyposeEdits edits = m_document->edits();
    try {
        m_backend->save(m_clipPath, m_clipName, editChanges(m_stored, edits));
    } catch (const std::exception& e) {
        m_error = QString::fromStdString(e.what());
        emit saveFailed(m_error);
        emit stateChanged();
        return false;
    }
    m_stored = edits;
    m_error.clear();
    m_document->undoStack()->setClean();
    emit saved(location());
    emit stateChanged();
    return true;
}

std::set<int> EditsStore::mergeOutside()
{
    if (m_clipPath.isEmpty())
        return {};
    KeyposeEdits stored;
    try {
        stored = m_backend->load(m_clipPath);
    } catch (const std::exception&) {
        return {}; // unreadable now (busy, being replaced): the next check tries again
    }
    if (stored == m_stored)
        return {};
    const KeyposeEdits local = m_document->edits();
    const KeyposeEdits merged = mergeEdits(m_stored, local, stored);
    m_stored = stored;
    std::set<int> changed;
    for (const auto& [frame, value] : editChanges(local, merged)) {
        (void)value;
        changed.insert(frame);
    }
    if (!changed.empty())
        m_document->setEdits(merged);
    if (hasUnsavedEdits())
        schedule(); // this window's own changes that are not stored yet
    else
        m_document->undoStack()->setClean();
    emit stateChanged();
    return changed;
}

void EditsStore::saveCopy(const QString& path)
{
    writeAtomically(path,
        QByteArray::fromStdString(
            editsToJsonText(m_clipName.empty() ? "demo" : m_clipName, m_document->edits())));
    if (m_clipPath.isEmpty() || path == location()) {
        m_stored = m_document->edits();
        m_error.clear();
        m_document->undoStack()->setClean();
        emit stateChanged();
    }
}

} // namespace keypose::ui
