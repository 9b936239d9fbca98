#include "ui/views/scale_space_plot.h"

#include "ui/models/keypose_document.h"

#include <QFontMetrics>
#include <QHash>
#include <QMap>
#include <algorithm>
#include <cmath>

namespace keypose::ui {

// Draws every chain in one pass: ~20 candidates × up to 72 links would be too many QCPCurves.
class ChainPlottable : public QCPAbstractPlottable {
public:
    struct Chain {
        int candidate = -1;
        QVector<QPointF> points;  // (time s, f Hz)
        QVector<double> u;
        bool keypose = false;
        double tMin = 0.0, tMax = 0.0; // time extent, to cull chains outside the visible range
    };

    ChainPlottable(QCPAxis* key, QCPAxis* value) : QCPAbstractPlottable(key, value)
    {
        setSelectable(QCP::stNone);
    }

    QVector<Chain> chains;
    QVector<QPointF> orphans;  // minima no candidate owns
    // Boundary-distorted zones (ScaleLevel::edgeZone): inner edge per scale, from fine to coarse.
    QVector<QPointF> leftEdge, rightEdge;
    double tStart = 0.0, tEnd = 0.0;
    QCPColorGradient gradient = viridisGradient();
    QCPRange uRange{0.0, 1.0};
    int selected = -1;
    // Two instances share the chains: the base (every chain thin, the edge zones, the orphan
    // minima) on the main layer, and the highlights (keypose and selected chains, drawn over
    // their thin selves) on a buffered layer of their own, so an edit or a selection repaints
    // only that layer instead of the whole picture.
    bool highlights = false;

    double selectTest(const QPointF&, bool, QVariant*) const override { return -1.0; }
    QCPRange getKeyRange(bool& found, QCP::SignDomain) const override
    {
        QCPRange r;
        found = false;
        for (const Chain& c : chains)
            for (const QPointF& p : c.points) {
                if (!found)
                    r = QCPRange(p.x(), p.x()), found = true;
                r.expand(p.x());
            }
        return r;
    }
    QCPRange getValueRange(bool& found, QCP::SignDomain, const QCPRange&) const override
    {
        found = !chains.isEmpty();
        return QCPRange(0.2, 8.0);
    }

    int nearest(const QPointF& pos, double pixels) const
    {
        int best = -1;
        double bestDist = pixels * pixels;
        for (const Chain& c : chains)
            for (const QPointF& p : c.points) {
                const QPointF px = coordsToPixels(p.x(), p.y());
                const double d = QPointF::dotProduct(px - pos, px - pos);
                if (d <= bestDist)
                    bestDist = d, best = c.candidate;
            }
        return best;
    }

    bool visible(const Chain& c, const QCPRange& r) const
    {
        return c.tMax >= r.lower && c.tMin <= r.upper;
    }
    // Dense: more visible chains than a quarter of the pane's pixel columns; they are drawn as
    // one picture at pixel resolution instead (rasterise), else one by one.
    bool dense() const
    {
        const QCPRange r = keyAxis()->range();
        const int limit = std::max(1, keyAxis()->axisRect()->width() / 4);
        int n = 0;
        for (const Chain& c : chains)
            if (visible(c, r) && ++n > limit)
                return true;
        return false;
    }
    bool lastDrawDense = false; // what the last draw did (tests)

protected:
    void draw(QCPPainter* painter) override
    {
        painter->setRenderHint(QPainter::Antialiasing, true);
        lastDrawDense = dense();
        if (!highlights)
            drawBase(painter);
        if (lastDrawDense)
            rasterise(painter);
        else
            drawChains(painter);
    }

    // The scale-space picture decimated to the pane's pixels (zoomed out on a long clip): per
    // pixel the largest u of the chain segments through it (base), or a keypose mask three
    // pixels wide (highlights); the selected chain is still drawn as a line over it.
    void rasterise(QCPPainter* painter)
    {
        const QRect area = keyAxis()->axisRect()->rect();
        const int w = area.width(), h = area.height();
        if (w <= 0 || h <= 0)
            return;
        const QCPRange r = keyAxis()->range();
        // Pixels without QCPAxis per point: x is linear in time, y depends on the scale only
        // (one of the analysis' few dozen), so it is looked up once per scale.
        const double xa = keyAxis()->coordToPixel(0.0);
        const double xk = keyAxis()->coordToPixel(1.0) - xa;
        QHash<double, double> yOf;
        const auto pixel = [&](const QPointF& p) {
            auto it = yOf.find(p.y());
            if (it == yOf.end())
                it = yOf.insert(p.y(), valueAxis()->coordToPixel(p.y()));
            return QPointF(xa + xk * p.x(), *it);
        };
        // Walks a chain's segments pixel by pixel (`half` pixels either side across), calling
        // visit(index into the pane's pixels, u of the segment).
        const int half = highlights ? 1 : 0;
        const auto trace = [&](const Chain& c, auto&& visit) {
            const auto segment = [&](QPointF a, QPointF b, float u) {
                const int steps = int(std::ceil(std::max(std::abs(b.x() - a.x()),
                                                         std::abs(b.y() - a.y()))));
                const QPointF step = steps > 0 ? (b - a) / steps : QPointF();
                QPointF p = a;
                for (int k = 0; k <= steps; ++k, p += step) {
                    const int y = int(std::floor(p.y())) - area.top();
                    if (y < 0 || y >= h)
                        continue;
                    for (int dx = -half; dx <= half; ++dx) {
                        const int x = int(std::floor(p.x())) + dx - area.left();
                        if (x >= 0 && x < w)
                            visit(size_t(y) * size_t(w) + size_t(x), u);
                    }
                }
            };
            QPointF prev = pixel(c.points[0]);
            if (c.points.size() == 1)
                segment(prev, prev, float(c.u[0]));
            for (int i = 1; i < c.points.size(); ++i) {
                const QPointF next = pixel(c.points[i]);
                segment(prev, next, float(0.5 * (c.u[i - 1] + c.u[i])));
                prev = next;
            }
        };
        QImage image(w, h, QImage::Format_ARGB32_Premultiplied);
        image.fill(Qt::transparent);
        QRgb* pixels = reinterpret_cast<QRgb*>(image.bits()); // w * 4 bytes a line: no padding
        if (!highlights) {
            std::vector<float> best(size_t(w) * size_t(h), -1.f);
            for (const Chain& c : chains)
                if (visible(c, r))
                    trace(c, [&](size_t i, float u) { best[i] = std::max(best[i], u); });
            for (size_t i = 0; i < best.size(); ++i)
                if (best[i] >= 0.f)
                    pixels[i] = gradient.color(best[i], uRange);
        } else {
            // The keypose mask is kept between draws as a per-pixel count of the chains over
            // it: an edit adds or removes one chain instead of tracing all of them again.
            MaskKey key { area, r, valueAxis()->range() };
            if (!(key == maskKey) || maskDrawn.size() != size_t(chains.size())) {
                maskKey = key;
                maskCount.assign(size_t(w) * size_t(h), 0);
                maskDrawn.assign(size_t(chains.size()), false);
            }
            for (int n = 0; n < chains.size(); ++n) {
                const Chain& c = chains[n];
                const bool want = c.keypose && c.candidate != selected && visible(c, r);
                if (want == bool(maskDrawn[size_t(n)]))
                    continue;
                const int delta = want ? 1 : -1;
                trace(c, [&](size_t i, float) { maskCount[i] += delta; });
                maskDrawn[size_t(n)] = want;
            }
            const QRgb mark = keyposeColour().rgb();
            for (size_t i = 0; i < maskCount.size(); ++i)
                if (maskCount[i] > 0)
                    pixels[i] = mark;
        }
        painter->setRenderHint(QPainter::Antialiasing, false);
        painter->drawImage(area.topLeft(), image);
        painter->setRenderHint(QPainter::Antialiasing, true);
        if (highlights)
            for (const Chain& c : chains)
                if (c.candidate == selected)
                    drawChain(painter, c);
    }

public:
    // What the keypose mask was traced for; another pane rectangle or range starts it again.
    struct MaskKey {
        QRect area;
        QCPRange key, value;
        bool operator==(const MaskKey& o) const
        {
            return area == o.area && key == o.key && value == o.value;
        }
    };
    void invalidateMask() { maskDrawn.clear(); }

private:
    MaskKey maskKey;
    std::vector<int> maskCount;
    std::vector<char> maskDrawn; // per chain: traced into maskCount

protected:
    void drawBase(QCPPainter* painter)
    {
        const QColor text = parentPlot()->palette().color(QPalette::Text);
        QColor faint = text;
        faint.setAlphaF(0.25);
        // Shade where each scale's trend is distorted by the clip's ends (minima there are kept,
        // as in the paper, but are less trustworthy).
        QColor shade = text;
        shade.setAlphaF(0.05);
        painter->setPen(Qt::NoPen);
        painter->setBrush(shade);
        auto shadeZone = [&](const QVector<QPointF>& edge, double outer) {
            if (edge.isEmpty())
                return;
            QVector<QPointF> poly;
            poly.push_back(coordsToPixels(outer, edge.front().y()));
            for (const QPointF& p : edge)
                poly.push_back(coordsToPixels(p.x(), p.y()));
            poly.push_back(coordsToPixels(outer, edge.back().y()));
            painter->drawPolygon(poly.constData(), poly.size());
        };
        shadeZone(leftEdge, tStart);
        shadeZone(rightEdge, tEnd);
        painter->setBrush(faint);
        // Orphans are in time order (per scale): only those in the visible range, one per
        // pixel (an hour has hundreds of thousands).
        const QCPRange r = keyAxis()->range();
        QPoint last(-1, -1);
        for (const QPointF& p : orphans) {
            if (p.x() < r.lower || p.x() > r.upper)
                continue;
            const QPointF px = coordsToPixels(p.x(), p.y());
            const QPoint cell = px.toPoint();
            if (cell == last)
                continue;
            last = cell;
            painter->drawEllipse(px, 1.2, 1.2);
        }
    }

    void drawChain(QCPPainter* painter, const Chain& c)
    {
        const bool isSelected = highlights && c.candidate == selected;
        const bool isKeypose = highlights && c.keypose;
        const double width = isKeypose ? 4.5 : 1.8;
        QVector<QPointF> px(c.points.size());
        for (int i = 0; i < c.points.size(); ++i)
            px[i] = coordsToPixels(c.points[i].x(), c.points[i].y());
        if (isSelected) {
            painter->setPen(QPen(selectedColour(), width + 5, Qt::SolidLine, Qt::RoundCap,
                                 Qt::RoundJoin));
            painter->drawPolyline(px.constData(), px.size());
        } else if (isKeypose) {
            painter->setPen(QPen(keyposeColour(), width + 3, Qt::SolidLine, Qt::RoundCap,
                                 Qt::RoundJoin));
            painter->drawPolyline(px.constData(), px.size());
        }
        if (px.size() == 1) {
            painter->setPen(Qt::NoPen);
            painter->setBrush(QColor(gradient.color(c.u[0], uRange)));
            painter->drawEllipse(px[0], width, width);
            return;
        }
        for (int i = 0; i + 1 < px.size(); ++i) {
            const double u = 0.5 * (c.u[i] + c.u[i + 1]);
            painter->setPen(QPen(QColor(gradient.color(u, uRange)), width, Qt::SolidLine,
                                 Qt::FlatCap, Qt::RoundJoin));
            painter->drawLine(px[i], px[i + 1]);
        }
    }

    void drawChains(QCPPainter* painter)
    {
        // Only the chains in the visible time range. Order: plain chains, then keyposes, then
        // the selected one, so emphasis is on top.
        const QCPRange r = keyAxis()->range();
        if (!highlights) {
            for (const Chain& c : chains)
                if (visible(c, r))
                    drawChain(painter, c);
            return;
        }
        for (const Chain& c : chains)
            if (c.keypose && c.candidate != selected && visible(c, r))
                drawChain(painter, c);
        for (const Chain& c : chains)
            if (c.candidate == selected)
                drawChain(painter, c);
    }
    void drawLegendIcon(QCPPainter*, const QRectF&) const override {}
};

ScaleSpacePlot::ScaleSpacePlot(KeyposeDocument* document, QWidget* parent)
    : TimePlot(parent), m_document(document)
{
    xAxis->setLabel(tr("time [s]"));
    yAxis->setLabel(tr("scale f [Hz]"));
    yAxis->setTickLabelPadding(3);
    yAxis->setLabelPadding(2);
    yAxis->setScaleType(QCPAxis::stLogarithmic);
    QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
    yAxis->setTicker(ticker);
    // The scales labelled from the lowest up, each one only where it is a label height and a gap
    // above the last one kept (issue 15: on the library's clip page 0.5 and 1 overlapped).
    const auto thin = [this, ticker] {
        const int least = QFontMetrics(yAxis->tickLabelFont()).height() + SpacedTicker::kLabelGap;
        QMap<double, QString> kept;
        double last = 0.0;
        for (double f : { 0.2, 0.5, 1.0, 2.0, 4.0, 8.0 }) {
            const double y = yAxis->coordToPixel(f);
            if (kept.isEmpty() || last - y >= least || axisRect()->height() <= 0) {
                kept.insert(f, QString::number(f));
                last = y;
            }
        }
        if (kept == ticker->ticks())
            return false;
        ticker->setTicks(kept);
        return true;
    };
    thin();
    connect(this, &QCustomPlot::afterLayout, this, [this, thin] {
        if (thin())
            queueReplot(this); // the ticks were made for the previous layout's height
    });
    yAxis->setSubTicks(false);
    yAxis->setRange(0.18, 9.0);

    m_chains = new ChainPlottable(xAxis, yAxis);
    m_chains->removeFromLegend();
    addLayer(QStringLiteral("highlights"), layer(QStringLiteral("main")), QCustomPlot::limAbove);
    m_highlightLayer = layer(QStringLiteral("highlights"));
    m_highlightLayer->setMode(QCPLayer::lmBuffered);
    m_highlights = new ChainPlottable(xAxis, yAxis);
    m_highlights->removeFromLegend();
    m_highlights->highlights = true;
    m_highlights->setLayer(m_highlightLayer);

    m_colorScale = new QCPColorScale(this);
    m_colorScale->setType(QCPAxis::atRight);
    m_colorScale->setGradient(viridisGradient());
    m_colorScale->setBarWidth(10);
    m_colorScale->axis()->setLabel(tr("u(f)"));
    // Its numbers a label height apart at least: a fixed tick count overlapped them (issue 15).
    installSpacedTicker(this, m_colorScale->axis());
    m_colorScale->axis()->ticker()->setTickCount(3);
    // Inside the axis rect (top right), so this pane keeps the same time-axis width as the others.
    axisRect()->insetLayout()->addElement(m_colorScale, QRectF(0.955, 0.04, 0.04, 0.6));
    m_colorScale->setMinimumMargins(QMargins(0, 0, 0, 0));
    const QColor text = palette().color(QPalette::Text);
    m_colorScale->axis()->setTickLabelColor(text);
    m_colorScale->axis()->setLabelColor(text);
    m_colorScale->axis()->setBasePen(QPen(text));
    m_colorScale->axis()->setTickPen(QPen(text));

    connect(document, &KeyposeDocument::analysisChanged, this, &ScaleSpacePlot::rebuild);
    connect(document, &KeyposeDocument::editsChanged, this, &ScaleSpacePlot::updateHighlights);
}

void ScaleSpacePlot::rebuild()
{
    m_chains->chains.clear();
    m_chains->orphans.clear();
    m_chains->leftEdge.clear();
    m_chains->rightEdge.clear();
    const Analysis* a = m_document->analysis();
    double uMax = 0.0;
    if (a) {
        for (int i = 0; i < int(a->candidates.size()); ++i) {
            ChainPlottable::Chain chain;
            chain.candidate = i;
            for (const ChainLink& link : a->candidates[i].chain) {
                chain.points.push_back(QPointF(a->timeOf(link.frame), link.hz));
                chain.u.push_back(link.u);
                uMax = std::max(uMax, link.u);
            }
            if (!chain.points.isEmpty()) {
                chain.tMin = chain.tMax = chain.points[0].x();
                for (const QPointF& p : chain.points) {
                    chain.tMin = std::min(chain.tMin, p.x());
                    chain.tMax = std::max(chain.tMax, p.x());
                }
                m_chains->chains.push_back(std::move(chain));
            }
        }
        for (const ScaleLevel& level : a->scales)
            for (size_t j = 0; j < level.minima.size(); ++j)
                if (j >= level.candidate.size() || level.candidate[j] < 0)
                    m_chains->orphans.push_back(QPointF(a->timeOf(level.minima[j]), level.hz));
        const int samples = int(a->speed.size());
        m_chains->tStart = a->timeOf(a->firstFrame);
        m_chains->tEnd = a->timeOf(a->firstFrame + std::max(0, samples - 1));
        for (const ScaleLevel& level : a->scales) {
            if (level.edgeZone <= 0)
                continue;
            const int zone = std::min(level.edgeZone, samples / 2);
            m_chains->leftEdge.push_back(QPointF(a->timeOf(a->firstFrame + zone), level.hz));
            m_chains->rightEdge.push_back(
                QPointF(a->timeOf(a->firstFrame + samples - 1 - zone), level.hz));
        }
        const double lo = std::min(a->params.fmin, a->params.fmax);
        const double hi = std::max(a->params.fmin, a->params.fmax);
        yAxis->setRange(lo / 1.12, hi * 1.12);
    }
    m_chains->uRange = QCPRange(0.0, uMax > 0 ? uMax : 1.0);
    m_colorScale->setDataRange(m_chains->uRange);
    m_highlights->chains = m_chains->chains;
    m_highlights->invalidateMask();
    m_highlights->uRange = m_chains->uRange;
    updateHighlights();
    queueReplot(this);  // the base layer changed too
}

void ScaleSpacePlot::updateHighlights()
{
    const Analysis* a = m_document->analysis();
    for (ChainPlottable::Chain& c : m_highlights->chains)
        c.keypose = a && m_document->isKeypose(a->candidates[c.candidate].frame);
    m_highlights->selected = m_selectedCandidate;
    m_highlightLayer->replot();  // only this layer: the base picture did not change
}

void ScaleSpacePlot::setSelectedCandidate(int candidate)
{
    m_selectedCandidate = candidate;
    updateHighlights();
}

int ScaleSpacePlot::candidateNear(const QPointF& pos, double pixels) const
{
    return m_chains->nearest(pos, pixels);
}

int ScaleSpacePlot::chainsInView() const
{
    int n = 0;
    for (const ChainPlottable::Chain& c : m_chains->chains)
        n += m_chains->visible(c, xAxis->range());
    return n;
}

bool ScaleSpacePlot::lastDrawDecimated() const
{
    return m_chains->lastDrawDense;
}

void ScaleSpacePlot::mousePressEvent(QMouseEvent* event)
{
    // A click on a chain selects its candidate (which also seeks to it); elsewhere it seeks.
    if (event->button() == Qt::LeftButton) {
        const int c = candidateNear(event->position());
        if (c >= 0) {
            emit candidateClicked(c);
            event->accept();
            return;
        }
    }
    TimePlot::mousePressEvent(event);
}

}  // namespace keypose::ui
