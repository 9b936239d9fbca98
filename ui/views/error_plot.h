// The reconstruction-error pane (issue 18): under the speed plot, e(f) — how far the clip rebuilt
// from the keyposes alone (slerp between them, core/evaluation/reconstruction.h) is from the clip
// at each frame, in body heights — so a person sees which stretch the keyposes do not explain.
// A dashed line gives uniform sampling's mean with as many keyposes, the baseline. Shown by
// View ▸ Reconstruction Error Curve (off by default); computed only while shown, again on each
// edit. A clip of up to kSyncJointFrames frames × joints is computed on the UI thread (a
// 2,000-frame, 57-joint clip takes ~3 ms, bench/keypose_bench_reconstruction; the original's
// positions are kept per clip so an edit needs forward kinematics of the rebuilt frames only);
// a longer one on a thread of its own, whose result is dropped when the edits moved on.
#pragma once

#include "core/evaluation/reconstruction.h"
#include "ui/views/time_plot.h"

#include <QThreadPool>
#include <memory>
#include <vector>

namespace keypose::ui {

class KeyposeDocument;

class ErrorPlot : public TimePlot {
    Q_OBJECT
public:
    // About 5,300 frames of a 57-joint clip: ~10 ms for the base (once per clip) + ~9 ms per
    // curve on this machine (bench/keypose_bench_reconstruction, scaled), under the 30 ms budget
    // even for the first curve; beyond, the background thread.
    static constexpr long long kSyncJointFrames = 300'000;

    explicit ErrorPlot(KeyposeDocument* document, QWidget* parent = nullptr);
    ~ErrorPlot() override;

    // Clips over `jointFrames` frames × joints are computed in the background (tests).
    void setSyncLimit(long long jointFrames) { m_syncLimit = jointFrames; }

    // Computing only while active (the pane shown); turning it on computes at once.
    void setActive(bool on);
    bool isActive() const { return m_active; }
    // The last result: e(f) over the analysed frames and the figures, and uniform sampling's.
    const Reconstruction& reconstruction() const { return m_result; }
    const ReconstructionError& uniformError() const { return m_uniform; }
    bool isComputing() const { return m_running > 0; }
    // The curve's points as drawn (one per analysed frame).
    int pointCount() const;

signals:
    void curveChanged(); // a new curve is drawn

private:
    void invalidate(); // a new clip or analysis: the base is stale
    void schedule(); // recompute on the next event-loop pass (edits come in bursts)
    void recompute();
    void show(Reconstruction result, ReconstructionError uniform);

    KeyposeDocument* m_document;
    QCPGraph* m_curve;
    QCPItemStraightLine* m_uniformLine;
    long long m_syncLimit = kSyncJointFrames;
    bool m_active = false;
    bool m_scheduled = false;
    std::shared_ptr<const ReconstructionBase> m_base; // for the clip shown, when small enough
    Reconstruction m_result;
    ReconstructionError m_uniform;
    QThreadPool m_pool;
    int m_generation = 0; // the job whose result is wanted
    int m_running = 0;
};

} // namespace keypose::ui
