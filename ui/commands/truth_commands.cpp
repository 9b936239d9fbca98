#include "ui/commands/truth_commands.h"

#include "ui/models/keypose_document.h"

#include <QCoreApplication>
#include <algorithm>

namespace keypose::ui {

namespace {

// Inserts (on) or erases `frame` in the ascending `frames`; false when it already was so.
bool setFrame(std::vector<int>& frames, int frame, bool on)
{
    const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
    const bool present = it != frames.end() && *it == frame;
    if (present == on)
        return false;
    if (on)
        frames.insert(it, frame);
    else
        frames.erase(it);
    return true;
}

} // namespace

SetTruthFrameCommand::SetTruthFrameCommand(KeyposeDocument* document, int frame, bool on,
                                           GroundTruth fresh, QUndoCommand* parent)
    : QUndoCommand(parent), m_document(document), m_frame(frame), m_on(on),
      m_fresh(std::move(fresh))
{
    m_fresh.frames.clear();
    setText(on ? QCoreApplication::translate("keypose", "Mark Frame %1 as Ground Truth").arg(frame)
               : QCoreApplication::translate("keypose", "Unmark Ground Truth at Frame %1")
                     .arg(frame));
}

void SetTruthFrameCommand::redo()
{
    std::optional<GroundTruth> truth = m_document->truth();
    m_created = !truth && m_on;
    m_changed = false;
    if (!truth && !m_on)
        return; // nothing to unmark
    if (m_created)
        truth = m_fresh;
    m_changed = setFrame(truth->frames, m_frame, m_on);
    if (m_created || m_changed)
        m_document->setTruth(std::move(truth));
}

void SetTruthFrameCommand::undo()
{
    if (m_created) {
        m_document->setTruth(std::nullopt);
        return;
    }
    if (!m_changed || !m_document->truth())
        return;
    std::optional<GroundTruth> truth = m_document->truth();
    setFrame(truth->frames, m_frame, !m_on);
    m_document->setTruth(std::move(truth));
}

MoveTruthFrameCommand::MoveTruthFrameCommand(KeyposeDocument* document, int from, int to,
                                             QUndoCommand* parent)
    : QUndoCommand(parent), m_document(document), m_from(from), m_to(to)
{
    setText(QCoreApplication::translate("keypose", "Move Ground Truth from Frame %1 to %2")
                .arg(from)
                .arg(to));
}

void MoveTruthFrameCommand::move(int from, int to)
{
    std::optional<GroundTruth> truth = m_document->truth();
    if (!truth || !m_document->isTruthFrame(from) || m_document->isTruthFrame(to))
        return;
    setFrame(truth->frames, from, false);
    setFrame(truth->frames, to, true);
    m_document->setTruth(std::move(truth));
}

void MoveTruthFrameCommand::redo() { move(m_from, m_to); }

void MoveTruthFrameCommand::undo() { move(m_to, m_from); }

SetTruthCategoryCommand::SetTruthCategoryCommand(KeyposeDocument* document, std::string category,
                                                 QUndoCommand* parent)
    : QUndoCommand(parent), m_document(document), m_category(std::move(category))
{
    m_previous = document->truth() ? document->truth()->category : std::string();
    setText(QCoreApplication::translate("keypose", "Set Ground-Truth Category to %1")
                .arg(QString::fromStdString(m_category)));
}

void SetTruthCategoryCommand::set(const std::string& category)
{
    std::optional<GroundTruth> truth = m_document->truth();
    if (!truth || truth->category == category)
        return;
    truth->category = category;
    m_document->setTruth(std::move(truth));
}

void SetTruthCategoryCommand::redo() { set(m_category); }
void SetTruthCategoryCommand::undo() { set(m_previous); }

} // namespace keypose::ui
