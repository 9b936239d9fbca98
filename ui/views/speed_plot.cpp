#include "ui/views/speed_plot.h"

#include "ui/models/keypose_document.h"

#include <QSet>
#include <algorithm>
#include <cmath>

namespace keypose::ui {

namespace {
const QColor kFilteredColours[] = {QColor(0x56, 0xB4, 0xE9), QColor(0x00, 0x9E, 0x73),
                                   QColor(0xCC, 0x79, 0xA7), QColor(0xE6, 0x9F, 0x00)};
}

SpeedPlot::SpeedPlot(KeyposeDocument* document, QWidget* parent)
    : TimePlot(parent), m_document(document)
{
    yAxis->setLabel(tr("speed V [bh/s]"));
    yAxis->setTickLabelPadding(3);
    yAxis->setLabelPadding(2);
    installSpacedTicker(this, yAxis);
    xAxis->setTickLabels(false);

    m_speed = addGraph();
    m_speed->setName(tr("V"));
    m_speed->setPen(QPen(palette().color(QPalette::Text), 1.4));

    // Markers on their own layer above the curves, so F[V,f] overlays never hide them.
    addLayer(QStringLiteral("markers"), layer(QStringLiteral("main")), QCustomPlot::limAbove);
    // Buffered: an edit moves markers only, and repaints this layer alone (not V and F[V,f]).
    layer(QStringLiteral("markers"))->setMode(QCPLayer::lmBuffered);
    m_candidates = addGraph();
    m_candidates->setName(tr("candidates"));
    m_candidates->setLineStyle(QCPGraph::lsNone);
    m_candidates->setScatterStyle(
        QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(candidateColour(), 1.6), Qt::NoBrush, 8));

    m_keyposes = addGraph();
    m_keyposes->setName(tr("keyposes"));
    m_keyposes->setLineStyle(QCPGraph::lsNone);
    m_keyposes->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDiamond,
                                                QPen(keyposeColour().darker(130), 1.2),
                                                keyposeColour(), 13));

    m_selected = addGraph();
    m_selected->setName(tr("selected"));
    m_selected->setLineStyle(QCPGraph::lsNone);
    m_selected->setScatterStyle(
        QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(selectedColour(), 2.5), Qt::NoBrush, 20));
    m_selected->removeFromLegend();
    m_method = addGraph();
    m_method->setLineStyle(QCPGraph::lsNone);
    m_method->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssTriangleInverted,
                                              QPen(methodColour().darker(140), 1.0),
                                              methodColour(), 10));
    m_method->removeFromLegend();
    for (QCPGraph* g : {m_keyposes, m_selected, m_method})
        g->setLayer(QStringLiteral("markers"));
    // Candidates on a buffered layer of their own, under the keyposes: every candidate is drawn
    // (a keypose's diamond covers its circle), so an edit does not touch this layer.
    addLayer(QStringLiteral("candidates"), layer(QStringLiteral("markers")), QCustomPlot::limBelow);
    layer(QStringLiteral("candidates"))->setMode(QCPLayer::lmBuffered);
    m_candidates->setLayer(QStringLiteral("candidates"));

    legend->setVisible(true);
    legend->setFont(QFont(font().family(), std::max(7, font().pointSize() - 1)));
    legend->setIconSize(18, 10);
    legend->setRowSpacing(-2);
    // In a row of its own above the curves, one line from the y axis on: inset in the axis rect
    // it hid the right end of V (and of any F[V,f]), which padding the y range would only shrink.
    legend->setFillOrder(QCPLegend::foColumnsFirst);
    legend->setMargins(QMargins(0, 0, 0, 0));
    auto* legendRow = new QCPLayoutGrid;
    plotLayout()->insertRow(0);
    plotLayout()->addElement(0, 0, legendRow);
    plotLayout()->setRowStretchFactor(0, 0.001);
    plotLayout()->setRowSpacing(0);
    legendRow->setMargins(QMargins(kLeftMargin, 2, kRightMargin, 0));
    legendRow->addElement(0, 0, legend); // taken out of the axis rect's inset layout
    legendRow->addElement(0, 1, new QCPLayoutElement(this)); // the rest of the row, empty
    legendRow->setColumnStretchFactor(0, 0.001);

    connect(xAxis, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this,
            &SpeedPlot::refreshDetail);
    connect(document, &KeyposeDocument::analysisChanged, this, &SpeedPlot::rebuild);
    connect(document, &KeyposeDocument::editsChanged, this, &SpeedPlot::updateMarkers);
}

double SpeedPlot::speedAt(int frame) const
{
    const Analysis* a = m_document->analysis();
    if (!a || a->speed.size() == 0)
        return 0.0;
    const int n = std::clamp(frame - a->firstFrame, 0, int(a->speed.size()) - 1);
    return a->speed[n];
}

void SpeedPlot::resizeEvent(QResizeEvent* event)
{
    refreshDetail(); // before the base class replots at the new size
    TimePlot::resizeEvent(event);
}

void SpeedPlot::refreshDetail()
{
    updateMarkersFor(false); // the markers in view too (the whole plot replots after this)
    const Analysis* a = m_document->analysis();
    const int columns = std::max(1, width() - kLeftMargin - kRightMargin);
    QVector<double> t, v;
    const auto feed = [&](QCPGraph* graph, const double* data, int n) {
        if (a)
            decimateMinMax(data, n, a->firstFrame, a->fps, xAxis->range(),
                           columns, t, v);
        else
            t.clear(), v.clear();
        graph->setData(t, v, true);
    };
    feed(m_speed, a ? a->speed.data() : nullptr, a ? int(a->speed.size()) : 0);
    for (size_t i = 0; i < m_filtered.size() && i < m_filteredData.size(); ++i)
        feed(m_filtered[i], m_filteredData[i].data(), int(m_filteredData[i].size()));
}

void SpeedPlot::rebuild()
{
    setFilteredScales(m_filteredHz);  // recomputes overlays, the curves, markers and y range
}

void SpeedPlot::setFilteredScales(const std::vector<double>& hz)
{
    for (QCPGraph* g : m_filtered)
        removeGraph(g);
    m_filtered.clear();
    m_filteredData.clear();
    m_filteredHz = hz;
    const Analysis* a = m_document->analysis();
    // The y range from every sample, not only the visible ones (it does not jump while panning).
    QCPRange y(0.0, 1.0);
    bool any = false;
    const auto expand = [&](const Eigen::VectorXd& v) {
        if (v.size() == 0)
            return;
        const QCPRange r(v.minCoeff(), v.maxCoeff());
        y = any ? QCPRange(std::min(y.lower, r.lower), std::max(y.upper, r.upper)) : r;
        any = true;
    };
    if (a && a->speed.size() > 0) {
        expand(a->speed);
        for (size_t i = 0; i < hz.size(); ++i) {
            m_filteredData.push_back(a->filteredSpeed(hz[i]));
            expand(m_filteredData.back());
            QCPGraph* g = addGraph();
            g->setName(tr("F[V, %1 Hz]").arg(hz[i], 0, 'f', 2));
            g->setPen(QPen(kFilteredColours[i % 4], 1.3));
            m_filtered.push_back(g);
        }
    }
    refreshDetail();
    // At least kMinSpeedSpan tall: a still clip's V (float noise, ~1e-9 bh/s) is a flat line at
    // 0, not noise blown up to ±7.5·10⁻⁸ whose long tick labels the fixed margin clipped.
    y.upper = std::max(y.upper, y.lower + kMinSpeedSpan);
    const double pad = 0.08 * y.size();
    yAxis->setRange(std::min(0.0, y.lower - pad), y.upper + pad);
    updateMarkersFor(false); // with the new y range
    queueReplot(this);  // the curves changed: every layer
}

void SpeedPlot::setSelectedCandidate(int candidate)
{
    m_selectedCandidate = candidate;
    updateMarkers();
}

void SpeedPlot::setMethodFrames(const std::vector<int>& frames, const QString& name)
{
    m_methodFrames = frames;
    m_method->setName(name);
    if (frames.empty())
        m_method->removeFromLegend();
    else
        m_method->addToLegend();
    updateMarkersFor(false);
    queueReplot(this); // the legend too
}

std::vector<int> SpeedPlot::methodFramesShown() const
{
    const Analysis* a = m_document->analysis();
    std::vector<int> out;
    if (!a)
        return out;
    for (auto it = m_method->data()->constBegin(); it != m_method->data()->constEnd(); ++it)
        out.push_back(int(std::lround(it->key * a->fps)));
    return out;
}

int SpeedPlot::candidatesDrawn() const
{
    return m_candidates->dataCount();
}

void SpeedPlot::updateMarkers()
{
    updateMarkersFor(true);
}

void SpeedPlot::updateMarkersFor(bool replotLayer)
{
    const Analysis* a = m_document->analysis();
    QVector<double> ct, cv, kt, kv, st, sv;
    // Only the markers in the visible range, one per 4×4-pixel cell (a marker is 8 to 13 px
    // wide, so the ones left out lie under the one drawn): an hour's 27,000 candidates would
    // otherwise be drawn one by one.
    const QCPRange xr = xAxis->range(), yr = yAxis->range();
    const double columns = std::max(1, width() - kLeftMargin - kRightMargin) / 4.0;
    const double rows
        = std::max(1, axisRect()->height() > 0 ? axisRect()->height() : height()) / 4.0;
    const auto keeper = [&](QSet<qint64>& cells) {
        return [&, cells = &cells](double t, double v) {
            if (t < xr.lower || t > xr.upper)
                return false;
            const qint64 cx = qint64(std::floor((t - xr.lower) / xr.size() * columns));
            const qint64 cy
                = qint64(std::floor((v - yr.lower) / std::max(yr.size(), 1e-12) * rows));
            const qint64 cell = cx * 100003 + cy;
            if (cells->contains(cell))
                return false;
            cells->insert(cell);
            return true;
        };
    };
    QSet<qint64> candidateCells, keyCells, methodCells;
    if (a && !replotLayer) { // the candidates depend on the range and size only, not on edits
        const auto keep = keeper(candidateCells);
        // Candidates only while they are readable (issue 17): when those in view are on average
        // closer than kMinCandidateSpacing px, a row of circles would be a solid bar, so none are
        // drawn (the curve's dips still show them); keyposes are always drawn.
        const auto inView = [&](const Candidate& c) { return a->timeOf(c.frame) < xr.lower; };
        const auto first = std::partition_point(a->candidates.begin(), a->candidates.end(), inView);
        const auto last = std::partition_point(first, a->candidates.end(),
            [&](const Candidate& c) { return a->timeOf(c.frame) <= xr.upper; });
        const double pixels = std::max(1, width() - kLeftMargin - kRightMargin);
        m_candidatesShown
            = last - first == 0 || pixels / double(last - first) >= kMinCandidateSpacing;
        for (const Candidate& c : a->candidates) {
            if (!m_candidatesShown)
                break;
            const double t = a->timeOf(c.frame), v = speedAt(c.frame);
            if (keep(t, v)) {
                ct.push_back(t);
                cv.push_back(v);
            }
        }
        m_candidates->setData(ct, cv, false);
    }
    if (a) {
        const auto keep = keeper(keyCells);
        for (int frame : m_document->keyposes()) {
            const double t = a->timeOf(frame), v = speedAt(frame);
            if (keep(t, v)) {
                kt.push_back(t);
                kv.push_back(v);
            }
        }
        if (m_selectedCandidate >= 0 && m_selectedCandidate < int(a->candidates.size())) {
            const int frame = a->candidates[m_selectedCandidate].frame;
            st.push_back(a->timeOf(frame));
            sv.push_back(speedAt(frame));
        }
    } else {
        m_candidates->setData(ct, cv, true);
    }
    m_keyposes->setData(kt, kv, true);
    m_selected->setData(st, sv, true);
    // The compared method: a row along the bottom (its keyposes need not lie on V's minima).
    QVector<double> mt, mv;
    if (a) {
        const double rowY = yr.lower + 0.07 * yr.size();
        const auto keep = keeper(methodCells);
        for (int frame : m_methodFrames) {
            const double t = a->timeOf(frame);
            if (keep(t, rowY)) {
                mt.push_back(t);
                mv.push_back(rowY);
            }
        }
    }
    m_method->setData(mt, mv, true);
    if (replotLayer)
        layer(QStringLiteral("markers"))->replot();
}

}  // namespace keypose::ui
