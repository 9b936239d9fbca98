// Undoable edits of the keypose set. Each command stores only the override it changes (not a
// snapshot of the document), except Reset, which must remember every override it clears.
#pragma once

#include "core/keypose/edits.h"

#include <QUndoCommand>
#include <optional>

namespace keypose::ui {

class KeyposeDocument;

// Makes `frame` a keypose (on) or not (off): checkbox, K, Delete, "add at current frame".
class SetKeyposeCommand : public QUndoCommand {
public:
    SetKeyposeCommand(KeyposeDocument* document, int frame, bool keypose,
                      QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;

private:
    KeyposeDocument* m_document;
    int m_frame;
    bool m_keypose;
    std::optional<bool> m_previous;  // the override before redo(); nullopt: automatic
};

// Drops every edit: back to the automatic result.
class ResetEditsCommand : public QUndoCommand {
public:
    explicit ResetEditsCommand(KeyposeDocument* document, QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;

private:
    KeyposeDocument* m_document;
    KeyposeEdits m_previous;
};

}  // namespace keypose::ui
