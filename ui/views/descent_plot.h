// The selected candidate's speed descent u(f) against scale f (log axis): the profile the
// intensity U sums (paper Eq. 4), shown beside the ranking.
#pragma once

#include <qcustomplot.h>

namespace keypose::ui {

class KeyposeDocument;

class DescentPlot : public QCustomPlot {
    Q_OBJECT
public:
    explicit DescentPlot(KeyposeDocument* document, QWidget* parent = nullptr);
    void setSelectedCandidate(int candidate);  // -1: empty plot with a hint
    int selectedCandidate() const { return m_candidate; }

private:
    void rebuild();

    KeyposeDocument* m_document;
    QCPGraph* m_graph;
    QCPTextElement* m_title;
    int m_candidate = -1;
};

}  // namespace keypose::ui
