// The speed pane: V (body heights/s) against time, candidates as hollow circles, keyposes as
// filled diamonds, the selected candidate ringed, and on request F[V,f] at chosen scales.
// Curves are drawn at the detail the pane can show: per pixel column the samples, or their
// minimum and maximum when there are more (decimateMinMax), recomputed when the visible range
// or the width changes, so zooming in shows every sample. A row of markers along the bottom shows
// another method's keyposes (the clip view's method switch, issue 8).
#pragma once

#include "ui/views/time_plot.h"

#include <Eigen/Core>
#include <vector>

namespace keypose::ui {

class KeyposeDocument;

class SpeedPlot : public TimePlot {
    Q_OBJECT
public:
    explicit SpeedPlot(KeyposeDocument* document, QWidget* parent = nullptr);
    static constexpr double kMinSpeedSpan = 0.1; // bh/s: the y axis is never shorter
    // Candidates are drawn only while those in view are at least this far apart on average.
    static constexpr double kMinCandidateSpacing = 4.0; // px
    bool candidatesShown() const { return m_candidatesShown; }
    int candidatesDrawn() const; // circles drawn (tests)

    void setSelectedCandidate(int candidate);  // -1: none
    int selectedCandidate() const { return m_selectedCandidate; }
    // Overlays F[V, hz] for each of `hz` (empty: none). Computed on demand.
    void setFilteredScales(const std::vector<double>& hz);
    const std::vector<double>& filteredScales() const { return m_filteredHz; }
    // The compared method's keyposes (file frames) and its name for the legend; empty: none.
    void setMethodFrames(const std::vector<int>& frames, const QString& name);
    // The method row's frames as drawn (tests): one per marker, in time order.
    std::vector<int> methodFramesShown() const;

protected:
    void resizeEvent(QResizeEvent* event) override;

private:
    void refreshDetail();  // the curves' points for the visible range and width
    void rebuild();        // new analysis
    void updateMarkers();  // edits or selection changed
    void updateMarkersFor(bool replotLayer);
    double speedAt(int frame) const;

    KeyposeDocument* m_document;
    QCPGraph* m_speed;
    QCPGraph* m_candidates;
    QCPGraph* m_keyposes;
    QCPGraph* m_selected;
    QCPGraph* m_method;
    std::vector<int> m_methodFrames;
    std::vector<QCPGraph*> m_filtered;
    std::vector<double> m_filteredHz;
    std::vector<Eigen::VectorXd> m_filteredData; // F[V, hz] per overlay, every sample
    int m_selectedCandidate = -1;
    bool m_candidatesShown = true;
};

}  // namespace keypose::ui
