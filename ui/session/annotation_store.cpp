#include "ui/session/annotation_store.h"

#include "core/clipdata/folder_home.h"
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

// No marks left: the clip has no ground truth (nothing to score against).
std::optional<GroundTruth> storableTruth(std::optional<GroundTruth> truth)
{
    if (truth && truth->frames.empty())
        truth.reset();
    return truth;
}

constexpr AnnotationKind kKinds[] = { AnnotationKind::Edits, AnnotationKind::Truth };

} // namespace

QString legacyAnnotationPath(const QString& clipPath, AnnotationKind kind, QString root)
{
    if (root.isEmpty())
        root = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)
            + (kind == AnnotationKind::Edits ? "/edits" : "/truth");
    const QString absolute = QFileInfo(clipPath).absoluteFilePath();
    const QByteArray hash
        = QCryptographicHash::hash(absolute.toUtf8(), QCryptographicHash::Sha1).toHex().left(16);
    return QDir(root).filePath(QFileInfo(clipPath).fileName() + "-" + QString::fromLatin1(hash)
        + (kind == AnnotationKind::Edits ? ".keypose.json" : ".truth.json"));
}

std::shared_ptr<ClipHome> makeFolderHome(
    QString perUserRoot, std::function<bool(const std::string&)> writable)
{
    FolderHomeOptions options;
    options.perUserRoot = perUserRoot.toStdString();
    options.writable = std::move(writable);
    options.legacyPath = [](const std::string& clipPath, AnnotationKind kind) {
        return legacyAnnotationPath(QString::fromStdString(clipPath), kind).toStdString();
    };
    return std::make_shared<FolderHome>(std::move(options));
}

AnnotationStore::AnnotationStore(KeyposeDocument* document, QObject* parent)
    : QObject(parent)
    , m_document(document)
    , m_home(makeFolderHome())
{
    // Saving is queued after the stack's index changed: push() has returned, the clean index is
    // the current one, and nothing here runs inside a command.
    m_pending.setSingleShot(true);
    m_pending.setInterval(0);
    connect(&m_pending, &QTimer::timeout, this, [this] {
        bool wrote = false;
        for (AnnotationKind kind : kKinds)
            if (hasUnsaved(kind) && !m_ref.isDemo()) {
                save(kind);
                wrote = true;
            }
        if (!wrote)
            emit stateChanged();
    });
    connect(
        document->undoStack(), &QUndoStack::indexChanged, &m_pending, qOverload<>(&QTimer::start));
}

AnnotationStore::~AnnotationStore()
{
    if (!m_pending.isActive() || m_ref.isDemo())
        return;
    for (AnnotationKind kind : kKinds) {
        if (!hasUnsaved(kind))
            continue;
        try {
            write(kind);
        } catch (const std::exception&) {
            // Nowhere left to say it; the close prompt already asked.
        }
    }
}

void AnnotationStore::setHome(std::shared_ptr<ClipHome> home)
{
    m_home = std::move(home);
}

KeyposeEdits AnnotationStore::open(const ClipRef& ref, QString* problem)
{
    m_pending.stop();
    m_ref = ref;
    m_storedEdits = {};
    m_storedTruth.reset();
    for (AnnotationKind kind : kKinds) {
        m_error[index(kind)].clear();
        m_readProblem[index(kind)].clear();
    }
    if (!ref.isDemo()) {
        try {
            m_storedEdits = m_home->edits(ref);
        } catch (const std::exception& e) {
            m_readProblem[0] = QString::fromStdString(e.what());
        }
        try {
            m_storedTruth = m_home->truth(ref);
        } catch (const std::exception& e) {
            m_readProblem[1] = QString::fromStdString(e.what());
        }
    }
    if (problem)
        *problem = m_readProblem[0];
    return m_storedEdits;
}

QString AnnotationStore::location(AnnotationKind kind) const
{
    return m_ref.isDemo() ? QString() : QString::fromStdString(m_home->location(m_ref, kind));
}

bool AnnotationStore::isFallback(AnnotationKind kind) const
{
    return !m_ref.isDemo() && m_home->isFallback(m_ref, kind);
}

bool AnnotationStore::hasUnsaved(AnnotationKind kind) const
{
    return kind == AnnotationKind::Edits ? m_document->edits() != m_storedEdits
                                         : !sameTruth(m_document->truth(), m_storedTruth);
}

bool AnnotationStore::flush(AnnotationKind kind)
{
    m_pending.stop();
    if (!hasUnsaved(kind))
        return true;
    return !m_ref.isDemo() && save(kind);
}

void AnnotationStore::write(AnnotationKind kind)
{
    if (kind == AnnotationKind::Edits) {
        m_home->changeEdits(m_ref, editChanges(m_storedEdits, m_document->edits()));
        return;
    }
    const std::optional<GroundTruth> truth = storableTruth(m_document->truth());
    if (truth)
        if (const std::string why = truthProblem(*truth); !why.empty())
            throw std::runtime_error(why);
    m_home->changeTruth(m_ref, m_storedTruth, truth);
}

bool AnnotationStore::save(AnnotationKind kind)
{
    m_pending.stop();
    if (m_ref.isDemo())
        return false;
    const KeyposeEdits edits = m_document->edits();
    const std::optional<GroundTruth> truth = m_document->truth();
    try {
        write(kind);
    } catch (const std::exception& e) {
        m_error[index(kind)] = QString::fromStdString(e.what());
        emit saveFailed(kind, m_error[index(kind)]);
        emit stateChanged();
        return false;
    }
    if (kind == AnnotationKind::Edits) {
        m_storedEdits = edits;
        m_document->undoStack()->setClean();
    } else {
        m_storedTruth = truth;
    }
    m_error[index(kind)].clear();
    emit saved(kind, location(kind));
    emit stateChanged();
    return true;
}

AnnotationStore::Merged AnnotationStore::mergeOutside()
{
    Merged out;
    if (m_ref.isDemo())
        return out;
    bool looked = false;
    KeyposeEdits stored;
    bool editsRead = true;
    try {
        stored = m_home->edits(m_ref);
    } catch (const std::exception&) {
        editsRead = false; // unreadable now (busy, being replaced): the next check tries again
    }
    if (editsRead && stored != m_storedEdits) {
        looked = true;
        const KeyposeEdits local = m_document->edits();
        const KeyposeEdits merged = mergeEdits(m_storedEdits, local, stored);
        m_storedEdits = stored;
        for (const auto& [frame, value] : editChanges(local, merged)) {
            (void)value;
            out.frames.insert(frame);
        }
        if (!out.frames.empty())
            m_document->setEdits(merged);
        if (!hasUnsaved(AnnotationKind::Edits))
            m_document->undoStack()->setClean();
    }
    std::optional<GroundTruth> storedTruth;
    bool truthRead = true;
    try {
        storedTruth = m_home->truth(m_ref);
    } catch (const std::exception&) {
        truthRead = false;
    }
    if (truthRead && !sameTruth(storedTruth, m_storedTruth)) {
        looked = true;
        const std::optional<GroundTruth> local = m_document->truth();
        const std::optional<GroundTruth> merged = mergeTruth(m_storedTruth, local, storedTruth);
        m_storedTruth = storedTruth;
        out.truth = !sameTruth(merged, local);
        if (out.truth)
            m_document->setTruth(merged);
    }
    if (!looked)
        return out;
    if (hasUnsaved(AnnotationKind::Edits) || hasUnsaved(AnnotationKind::Truth))
        m_pending.start(); // this window's own changes that are not stored yet
    emit stateChanged();
    return out;
}

void AnnotationStore::saveCopy(const QString& path)
{
    writeAtomically(path,
        QByteArray::fromStdString(editsToJsonText(
            m_ref.isDemo() ? std::string("demo") : m_ref.name(), m_document->edits())));
    if (m_ref.isDemo() || path == location(AnnotationKind::Edits)) {
        m_storedEdits = m_document->edits();
        m_error[0].clear();
        m_document->undoStack()->setClean();
        emit stateChanged();
    }
}

} // namespace keypose::ui
