#include "core/clipdata/demo_home.h"

#include "core/model/demo_clip.h"

namespace keypose {

Clip DemoHome::load(const ClipRef&, const Params&) const
{
    return makeDemoClip();
}

KeyposeEdits DemoHome::edits(const ClipRef&) const
{
    std::lock_guard lock(m_mutex);
    return m_edits;
}

void DemoHome::changeEdits(const ClipRef&, const EditChanges& changes)
{
    std::lock_guard lock(m_mutex);
    applyChanges(m_edits, changes);
}

std::optional<GroundTruth> DemoHome::truth(const ClipRef&) const
{
    std::lock_guard lock(m_mutex);
    return m_truth;
}

void DemoHome::changeTruth(
    const ClipRef&, const std::optional<GroundTruth>& base, const std::optional<GroundTruth>& local)
{
    std::lock_guard lock(m_mutex);
    m_truth = mergeTruth(base, local, m_truth);
}

std::string DemoHome::note(const ClipRef&) const
{
    std::lock_guard lock(m_mutex);
    return m_note;
}

void DemoHome::setNote(const ClipRef&, const std::string& note)
{
    std::lock_guard lock(m_mutex);
    m_note = note;
}

} // namespace keypose
