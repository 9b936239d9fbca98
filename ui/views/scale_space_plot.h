// The scale-space pane (paper Fig. 6): time across, scale f on a log axis (fmax at the top, fmin at
// the bottom), each candidate's chain of minima drawn through its links, coloured by u(f) with a
// viridis colour scale; keyposes' chains thick, the selected candidate's chain outlined.
#pragma once

#include "ui/views/time_plot.h"

namespace keypose::ui {

class KeyposeDocument;
class ChainPlottable;

class ScaleSpacePlot : public TimePlot {
    Q_OBJECT
public:
    explicit ScaleSpacePlot(KeyposeDocument* document, QWidget* parent = nullptr);

    void setSelectedCandidate(int candidate);
    int selectedCandidate() const { return m_selectedCandidate; }
    // The candidate whose chain passes within `pixels` of `pos`, or -1.
    int candidateNear(const QPointF& pos, double pixels = 6.0) const;

signals:
    void candidateClicked(int candidate);

protected:
    void mousePressEvent(QMouseEvent* event) override;

private:
    void rebuild();
    void updateHighlights();

    KeyposeDocument* m_document;
    ChainPlottable* m_chains;      // every chain, thin, with the edge zones (main layer)
    ChainPlottable* m_highlights;  // keypose and selected chains (own buffered layer)
    QCPLayer* m_highlightLayer;
    QCPColorScale* m_colorScale;
    int m_selectedCandidate = -1;
};

}  // namespace keypose::ui
