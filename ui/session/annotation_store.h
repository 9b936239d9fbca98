// One clip's annotations — its keypose edits and its ground truth, two kinds over one store —
// in the clip's home (core/clipdata: its folder, the per-user fallback, or the library), when
// they are written, and what a failed write does (docs/ui.md, "Edits", "Ground truth"). Writes
// happen after each change of the document's undo stack, from a queued slot — never inside an
// undo command, never behind a dialog. What is written is what changed (the frames, the marks),
// never the whole set; another writer's changes are merged in without an undo step (issue 14).
#pragma once

#include "core/clipdata/clip_home.h"

#include <QObject>
#include <QString>
#include <QTimer>
#include <memory>
#include <optional>
#include <set>

namespace keypose::ui {

class KeyposeDocument;

// The default home of a clip opened from a folder: FolderHome with the per-user fallback of
// core/clipdata/per_user (`perUserRoot` overrides), reading the files an older Keypose kept in
// Qt's AppDataLocation (`legacyAnnotationPath`) until the first save writes the new place.
std::shared_ptr<ClipHome> makeFolderHome(
    QString perUserRoot = {}, std::function<bool(const std::string&)> writable = {});
// Where Keypose before issue 15 kept a read-only folder's annotations: `<root>/edits` or
// `<root>/truth` (root: QStandardPaths::AppDataLocation) + "/<clip name>-<16 hex of SHA-1 of
// the clip's absolute path>.keypose.json" / ".truth.json". Read only (migration).
QString legacyAnnotationPath(const QString& clipPath, AnnotationKind kind, QString root = {});

class AnnotationStore : public QObject {
    Q_OBJECT
public:
    explicit AnnotationStore(KeyposeDocument* document, QObject* parent = nullptr);
    // An annotation still queued is written (the window closes before the timer fired).
    ~AnnotationStore() override;

    void setHome(std::shared_ptr<ClipHome> home);
    ClipHome* home() const { return m_home.get(); }

    // A clip is about to be shown: reads its stored edits and ground truth now, on the UI
    // thread (a re-opened clip gets what the last save wrote); returns the edits. `problem`
    // says why stored edits that exist could not be read (ignored, replaced on the next save);
    // storedTruth() / readProblem(Truth) give the truth. The demo clip (empty path) has none.
    KeyposeEdits open(const ClipRef& ref, QString* problem);
    const ClipRef& clip() const { return m_ref; }
    QString clipPath() const { return QString::fromStdString(m_ref.path); }
    std::optional<GroundTruth> storedTruth() const { return m_storedTruth; }
    QString readProblem(AnnotationKind kind) const { return m_readProblem[index(kind)]; }

    QString location(AnnotationKind kind) const; // empty for the demo clip
    bool isFallback(AnnotationKind kind) const;
    bool hasUnsaved(AnnotationKind kind) const;
    QString lastError(AnnotationKind kind) const { return m_error[index(kind)]; }

    // Writes now if anything of that kind is not stored; true when all is stored afterwards.
    bool flush(AnnotationKind kind);
    // Writes now (Ctrl+S, Retry); false and saveFailed() when it cannot.
    bool save(AnnotationKind kind);
    // A copy of the edits at `path` (sidecar format); throws on failure. For the demo clip the
    // copy is the only store, so it counts as saved.
    void saveCopy(const QString& path);

    // Another writer (a script, another window) may have changed the stored annotations: reads
    // them again and merges them into the document (mergeEdits / mergeTruth: what changed here
    // and is not stored yet keeps this window's value, everything else takes the stored one),
    // without an undo step. Never called inside a command.
    struct Merged {
        std::set<int> frames; // frames whose keypose state changed in the document
        bool truth = false; // the document's ground truth changed
    };
    Merged mergeOutside();

signals:
    void saved(keypose::AnnotationKind kind, const QString& location);
    void saveFailed(keypose::AnnotationKind kind, const QString& error);
    void stateChanged(); // hasUnsaved() or lastError() may have changed

private:
    static int index(AnnotationKind kind) { return kind == AnnotationKind::Edits ? 0 : 1; }
    void write(AnnotationKind kind); // throws

    KeyposeDocument* m_document;
    std::shared_ptr<ClipHome> m_home;
    ClipRef m_ref;
    KeyposeEdits m_storedEdits; // what the home holds for the open clip
    std::optional<GroundTruth> m_storedTruth;
    QString m_error[2];
    QString m_readProblem[2];
    QTimer m_pending; // the queued autosave
};

} // namespace keypose::ui
