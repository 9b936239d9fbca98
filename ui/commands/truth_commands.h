// Undoable edits of a clip's ground truth (issue 8): mark / unmark one frame, move one mark,
// change its category (issue 15).
// Each command stores only the frame it changes; the first mark of a clip without ground truth
// creates it from a template (category, maker) and its undo removes it again.
#pragma once

#include "core/evaluation/truth.h"

#include <QUndoCommand>
#include <string>

namespace keypose::ui {

class KeyposeDocument;

// Marks `frame` as a ground-truth keypose (on) or unmarks it (off). `fresh` is the truth to
// start from when the document has none (frames are ignored).
class SetTruthFrameCommand : public QUndoCommand {
public:
    SetTruthFrameCommand(KeyposeDocument* document, int frame, bool on, GroundTruth fresh,
                         QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;

private:
    KeyposeDocument* m_document;
    int m_frame;
    bool m_on;
    GroundTruth m_fresh;
    bool m_created = false; // redo() made the truth: undo() removes it
    bool m_changed = false; // the frame was not already as asked
};

// Moves the mark at `from` to `to` (a drag on the timeline's truth row). `to` must be free.
class MoveTruthFrameCommand : public QUndoCommand {
public:
    MoveTruthFrameCommand(KeyposeDocument* document, int from, int to,
                          QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;

private:
    void move(int from, int to);
    KeyposeDocument* m_document;
    int m_from;
    int m_to;
};

// Sets the category of the clip's ground truth (the clip view's category box); no truth: a
// no-op. Undo puts the previous category back.
class SetTruthCategoryCommand : public QUndoCommand {
public:
    SetTruthCategoryCommand(KeyposeDocument* document, std::string category,
                            QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;

private:
    void set(const std::string& category);
    KeyposeDocument* m_document;
    std::string m_category;
    std::string m_previous;
};

} // namespace keypose::ui
