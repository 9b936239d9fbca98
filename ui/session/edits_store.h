// Where a clip's keypose edits are kept, when they are written, and what a failed write does.
// EditsBackend is the place (a sidecar file, or the library's database); EditsStore decides
// when: after each change of the document's undo stack, from a queued slot — never inside an
// undo command, never behind a dialog (docs/ui.md, "Edits"). What is written is the frames that
// changed, never the whole set, and another writer's changes are merged in (issue 14).
#pragma once

#include "core/keypose/edits.h"

#include <QObject>
#include <QString>
#include <QTimer>
#include <functional>
#include <memory>
#include <set>
#include <string>

namespace keypose::ui {

class KeyposeDocument;

// One place that holds the edits of every clip it is asked about. Errors are exceptions
// (std::exception) with a message for a person.
class EditsBackend {
public:
    virtual ~EditsBackend() = default;
    // Where the edits of `clipPath` are read and written, as a person would name it.
    virtual QString location(const QString& clipPath) const = 0;
    // True when the location is not the usual one (a read-only folder's per-user fallback).
    virtual bool isFallback(const QString& clipPath) const = 0;
    // The stored edits; empty when there are none yet.
    virtual KeyposeEdits load(const QString& clipPath) const = 0;
    // Stores these per-frame changes on top of what is stored now, atomically (all or nothing);
    // frames not named keep whatever another writer stored for them.
    virtual void save(
        const QString& clipPath, const std::string& clipName, const EditChanges& changes)
        = 0;
};

// `<clip>.keypose.json` beside the clip; when the clip's folder is not writable, a file in the
// per-user store (`perUserRoot`, default QStandardPaths::AppDataLocation + "/edits"), named by a
// hash of the clip's absolute path. A sidecar shipped beside a clip in a read-only folder is
// read until the first edit lands in the per-user store.
class SidecarBackend : public EditsBackend {
public:
    using FolderProbe = std::function<bool(const QString& folder)>;
    explicit SidecarBackend(QString perUserRoot = {}, FolderProbe writable = {});

    QString location(const QString& clipPath) const override;
    bool isFallback(const QString& clipPath) const override;
    KeyposeEdits load(const QString& clipPath) const override;
    // Reads the file as it is now, applies the changes, writes it again (QSaveFile).
    void save(
        const QString& clipPath, const std::string& clipName, const EditChanges& changes) override;

    QString besidePath(const QString& clipPath) const;
    QString perUserPath(const QString& clipPath) const;

private:
    QString m_root;
    FolderProbe m_writable;
};

// The edits store of one window: which clip is open, what is on disk, the autosave.
class EditsStore : public QObject {
    Q_OBJECT
public:
    explicit EditsStore(KeyposeDocument* document, QObject* parent = nullptr);
    ~EditsStore() override;

    void setBackend(std::unique_ptr<EditsBackend> backend);
    EditsBackend* backend() const { return m_backend.get(); }

    // A clip is about to be shown: returns its stored edits (read now, on the UI thread, so a
    // re-opened clip gets what the last save wrote). `problem` says why stored edits that exist
    // could not be read (they are then ignored and replaced on the next save). An empty path is
    // the generated demo clip, which has no store.
    KeyposeEdits open(const QString& clipPath, const std::string& clipName, QString* problem);

    QString clipPath() const { return m_clipPath; }
    QString location() const; // empty for the demo clip
    bool isFallback() const;
    bool hasUnsavedEdits() const;
    QString lastError() const { return m_error; }

    // Writes now if anything is not stored; true when everything is stored afterwards.
    bool flush();
    // Writes now (Ctrl+S, Retry); false and saveFailed() when it cannot.
    bool save();
    // A copy of the edits at `path` (sidecar format); throws on failure. For the demo clip the
    // copy is the only store, so it counts as saved.
    void saveCopy(const QString& path);

    // Another writer (a script, another window) may have changed the stored edits: reads them
    // again and merges them into the document (mergeEdits: frames changed here and not yet
    // stored keep this window's value, every other frame takes the stored one), without an undo
    // step — the undo history keeps undoing this window's own changes, frame by frame. Returns
    // the frames whose keypose state changed in the document. Never called inside a command.
    std::set<int> mergeOutside();

signals:
    void saved(const QString& location);
    void saveFailed(const QString& error);
    void stateChanged(); // hasUnsavedEdits() or lastError() may have changed

private:
    void schedule();

    KeyposeDocument* m_document;
    std::unique_ptr<EditsBackend> m_backend;
    QString m_clipPath;
    std::string m_clipName;
    KeyposeEdits m_stored; // what the backend holds for the open clip
    QString m_error;
    QTimer m_pending; // the queued autosave
};

} // namespace keypose::ui
