#include "ui/commands/keypose_commands.h"

#include "ui/models/keypose_document.h"

#include <QCoreApplication>

namespace keypose::ui {

SetKeyposeCommand::SetKeyposeCommand(KeyposeDocument* document, int frame, bool keypose,
                                     QUndoCommand* parent)
    : QUndoCommand(parent), m_document(document), m_frame(frame), m_keypose(keypose)
{
    const bool manual = document->candidateAt(frame) < 0;
    setText(keypose ? QCoreApplication::translate("keypose", manual ? "Add Keypose at Frame %1"
                                                                    : "Mark Frame %1 as Keypose")
                          .arg(frame)
                    : QCoreApplication::translate("keypose", "Remove Keypose at Frame %1")
                          .arg(frame));
}

void SetKeyposeCommand::redo()
{
    KeyposeEdits edits = m_document->edits();
    if (auto it = edits.overrides.find(m_frame); it != edits.overrides.end())
        m_previous = it->second;
    else
        m_previous.reset();
    setKeypose(edits, m_document->automaticKeyposes(), m_frame, m_keypose);
    m_document->setEdits(edits);
}

void SetKeyposeCommand::undo()
{
    KeyposeEdits edits = m_document->edits();
    if (m_previous)
        edits.overrides[m_frame] = *m_previous;
    else
        edits.overrides.erase(m_frame);
    m_document->setEdits(edits);
}

ResetEditsCommand::ResetEditsCommand(KeyposeDocument* document, QUndoCommand* parent)
    : QUndoCommand(parent), m_document(document)
{
    setText(QCoreApplication::translate("keypose", "Reset to Automatic Keyposes"));
}

void ResetEditsCommand::redo()
{
    m_previous = m_document->edits();
    m_document->setEdits({});
}

void ResetEditsCommand::undo()
{
    // Only the overrides this reset cleared come back: a frame another writer changed since
    // (merged by AnnotationStore::mergeOutside) keeps its value.
    KeyposeEdits edits = m_document->edits();
    for (const auto& [frame, on] : m_previous.overrides)
        edits.overrides[frame] = on;
    m_document->setEdits(edits);
}

}  // namespace keypose::ui
