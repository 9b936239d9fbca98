// The speed pane: V (body heights/s) against time, candidates as hollow circles, keyposes as
// filled diamonds, the selected candidate ringed, and on request F[V,f] at chosen scales.
#pragma once

#include "ui/views/time_plot.h"

#include <vector>

namespace keypose::ui {

class KeyposeDocument;

class SpeedPlot : public TimePlot {
    Q_OBJECT
public:
    explicit SpeedPlot(KeyposeDocument* document, QWidget* parent = nullptr);

    void setSelectedCandidate(int candidate);  // -1: none
    int selectedCandidate() const { return m_selectedCandidate; }
    // Overlays F[V, hz] for each of `hz` (empty: none). Computed on demand.
    void setFilteredScales(const std::vector<double>& hz);
    const std::vector<double>& filteredScales() const { return m_filteredHz; }

private:
    void rebuild();        // new analysis
    void updateMarkers();  // edits or selection changed
    double speedAt(int frame) const;

    KeyposeDocument* m_document;
    QCPGraph* m_speed;
    QCPGraph* m_candidates;
    QCPGraph* m_keyposes;
    QCPGraph* m_selected;
    std::vector<QCPGraph*> m_filtered;
    std::vector<double> m_filteredHz;
    int m_selectedCandidate = -1;
};

}  // namespace keypose::ui
