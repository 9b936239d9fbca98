// Where a clip's ground truth is kept, when it is written, and what a failed write does — the
// EditsStore's rules for the truth track (issue 8; docs/ui.md, "Ground truth"). TruthBackend is
// the place: `<clip>.truth.json` beside the clip (a per-user file when the folder is read-only),
// or the library's database. TruthStore writes after each change of the document's undo stack,
// from a queued slot — never inside an undo command, never behind a dialog.
#pragma once

#include "core/evaluation/truth.h"
#include "ui/session/edits_store.h"

#include <QObject>
#include <QString>
#include <QTimer>
#include <memory>
#include <optional>

namespace keypose::ui {

class KeyposeDocument;

// Errors are exceptions (std::exception) with a message for a person.
class TruthBackend {
public:
    virtual ~TruthBackend() = default;
    virtual QString location(const QString& clipPath) const = 0;
    virtual bool isFallback(const QString& clipPath) const = 0;
    // The stored truth, or nullopt when the clip has none.
    virtual std::optional<GroundTruth> load(const QString& clipPath) const = 0;
    // Stores the change from `base` (what this writer last read or stored) to `truth` on top of
    // what is stored now (mergeTruth: another writer's marks are kept), atomically; no marks
    // left removes the stored truth.
    virtual void save(const QString& clipPath, const std::optional<GroundTruth>& base,
                      const std::optional<GroundTruth>& truth)
        = 0;
};

// `<clip>.truth.json` beside the clip (truthPathFor, written by saveTruth: temp + rename); when
// the folder is not writable, `<perUserRoot>/<clip name>-<hash of its path>.truth.json` (default
// root QStandardPaths::AppDataLocation + "/truth"), silently. A truth file shipped beside a
// read-only clip is read until the first change lands in the per-user file.
class TruthFileBackend : public TruthBackend {
public:
    explicit TruthFileBackend(QString perUserRoot = {}, SidecarBackend::FolderProbe writable = {});

    QString location(const QString& clipPath) const override;
    bool isFallback(const QString& clipPath) const override;
    std::optional<GroundTruth> load(const QString& clipPath) const override;
    void save(const QString& clipPath, const std::optional<GroundTruth>& base,
              const std::optional<GroundTruth>& truth) override;

    QString besidePath(const QString& clipPath) const;
    QString perUserPath(const QString& clipPath) const;

private:
    QString m_root;
    SidecarBackend m_paths; // the edits' per-user naming and folder probe, shared
};

// Field by field (GroundTruth has no operator==).
bool sameTruth(const std::optional<GroundTruth>& a, const std::optional<GroundTruth>& b);

// The truth store of one clip view: which clip is open, what is stored, the autosave.
class TruthStore : public QObject {
    Q_OBJECT
public:
    explicit TruthStore(KeyposeDocument* document, QObject* parent = nullptr);
    ~TruthStore() override;

    void setBackend(std::unique_ptr<TruthBackend> backend);
    TruthBackend* backend() const { return m_backend.get(); }

    // A clip is about to be shown: its stored truth (nullopt: none, or unreadable — then
    // `problem` says why, and the next change replaces it). Empty path: the demo, no store.
    std::optional<GroundTruth> open(const QString& clipPath, QString* problem);

    QString clipPath() const { return m_clipPath; }
    QString location() const; // empty for the demo clip
    bool isFallback() const;
    bool hasUnsavedTruth() const;
    QString lastError() const { return m_error; }

    bool flush(); // writes now if anything is not stored; true when all is stored afterwards
    bool save(); // writes now; false and saveFailed() when it cannot
    // Another writer's changes to the stored truth merged into the document (mergeTruth), as
    // EditsStore::mergeOutside does for edits; true when the document changed.
    bool mergeOutside();

signals:
    void saved(const QString& location);
    void saveFailed(const QString& error);
    void stateChanged();

private:
    KeyposeDocument* m_document;
    std::unique_ptr<TruthBackend> m_backend;
    QString m_clipPath;
    std::optional<GroundTruth> m_stored;
    QString m_error;
    QTimer m_pending;
};

} // namespace keypose::ui
