// The open clip, its analysis and the person's keypose edits, its ground truth (issue 8), and the
// undo stack that changes them: the one source of truth for what every view shows. Only undo
// commands call setEdits() and setTruth() (and the clip view, once, when a clip's stored truth
// is read, and the stores when they merge another writer's changes — AnnotationStore::mergeOutside).
#pragma once

#include "core/evaluation/truth.h"
#include "core/keypose/analysis.h"
#include "core/keypose/edits.h"
#include "core/model/clip.h"

#include <QObject>
#include <QUndoStack>
#include <memory>
#include <optional>
#include <set>
#include <vector>

namespace keypose::ui {

// The clip as the views draw it (KeyposeDocument::drawClip()): `clip` itself (the same object,
// no copy) when `up` is +Y, else an upright copy. Null for a null clip.
std::shared_ptr<const Clip> makeDrawClip(std::shared_ptr<const Clip> clip, const UpAxis& up);

class KeyposeDocument : public QObject {
    Q_OBJECT
public:
    explicit KeyposeDocument(QObject* parent = nullptr);

    // A new clip: replaces clip, analysis and edits and clears the undo history. clipChanged()
    // comes first (views borrowing the old clip switch to the new one before it is released).
    // `drawClip` is makeDrawClip(clip, analysis->roles.up), made beforehand off this thread
    // (ClipSession's worker): for a long clip it is a copy of the whole motion matrix.
    void reset(std::shared_ptr<const Clip> clip, std::shared_ptr<const Clip> drawClip,
               std::shared_ptr<const Analysis> analysis, KeyposeEdits edits = {});
    // The same, making the draw clip here, on the calling thread (tests, short clips).
    void reset(std::shared_ptr<const Clip> clip, std::shared_ptr<const Analysis> analysis,
               KeyposeEdits edits = {});
    // The same without a clip (models and tests that need only the analysis).
    void reset(std::shared_ptr<const Analysis> analysis, KeyposeEdits edits = {})
    {
        reset(nullptr, std::move(analysis), std::move(edits));
    }
    // Same clip, new parameters: the edits (per-frame overrides) and the undo history are kept.
    void setAnalysis(std::shared_ptr<const Analysis> analysis);

    const Clip* clip() const { return m_clip.get(); }
    std::shared_ptr<const Clip> sharedClip() const { return m_clip; }
    // The clip as the 3-D view, the strip and exports draw it: turned so that the rest pose's
    // up axis (analysis()->roles.up) is +Y (issue 10, "upright and to scale"); the clip itself
    // when it already is. Keyposes are the same either way (Eq. 1 is in the pelvis frame).
    const Clip* drawClip() const { return m_drawClip.get(); }
    std::shared_ptr<const Clip> sharedDrawClip() const { return m_drawClip; }
    const Analysis* analysis() const { return m_analysis.get(); }
    std::shared_ptr<const Analysis> sharedAnalysis() const { return m_analysis; }
    const KeyposeEdits& edits() const { return m_edits; }
    const std::vector<int>& automaticKeyposes() const;
    // Keyposes after edits, time order (cached).
    const std::vector<int>& keyposes() const { return m_keyposes; }
    bool isKeypose(int frame) const { return m_keyposeSet.count(frame) != 0; }
    // Index into analysis()->candidates of the candidate at `frame`, or -1 (manual keypose).
    int candidateAt(int frame) const;
    // Keyposes that are not candidates (added by hand at an arbitrary frame), time order.
    std::vector<int> manualKeyposes() const;

    // The clip's ground truth (frames ascending, distinct), or nullopt when it has none. A new
    // clip has none until the clip view reads the stored one.
    const std::optional<GroundTruth>& truth() const { return m_truth; }
    bool isTruthFrame(int frame) const;

    QUndoStack* undoStack() { return &m_undo; }

    // Used by the undo commands.
    void setEdits(const KeyposeEdits& edits);
    void setTruth(std::optional<GroundTruth> truth);

signals:
    void clipChanged();
    void analysisChanged();
    void editsChanged();
    void truthChanged();

private:
    void refresh();

    std::shared_ptr<const Clip> m_clip;
    std::shared_ptr<const Clip> m_drawClip;
    std::shared_ptr<const Analysis> m_analysis;
    KeyposeEdits m_edits;
    std::optional<GroundTruth> m_truth;
    std::vector<int> m_keyposes;
    std::set<int> m_keyposeSet;
    std::vector<int> m_candidateFrames;  // sorted, parallel to m_candidateIndex
    std::vector<int> m_candidateIndex;
    QUndoStack m_undo;
};

}  // namespace keypose::ui
