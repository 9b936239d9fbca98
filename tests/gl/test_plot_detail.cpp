// The plots draw at the detail the screen can show and zoom in to full detail (issue 9, "Long
// clips in the window"). QtTest, QT_QPA_PLATFORM=offscreen (no GL), label "ui".
// Checked against brute-force computations on the real clip's samples, not against the plots'
// own code: per pixel column the curve keeps the samples' minimum and maximum; zoomed in, it is
// the samples themselves; the scale-space pane draws the chains in view, as one picture when
// there are more chains than it has room for.
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "ui/models/keypose_document.h"
#include "ui/views/scale_space_plot.h"
#include "ui/views/speed_plot.h"

#include <QApplication>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <map>

using namespace keypose;
using namespace keypose::ui;

class PlotDetailTests : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void speedCurveKeepsEachColumnsExtremes();
    void speedCurveZoomedInIsEverySample();
    void scaleSpaceDrawsTheChainsInView();

private:
    std::shared_ptr<const Analysis> m_analysis;
};

void PlotDetailTests::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/13_10.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    m_analysis = std::make_shared<Analysis>(analyze(clip));
    QVERIFY(m_analysis->speed.size() > 2000);
}

namespace {
struct Samples {
    std::vector<double> t, v;
};

Samples samplesOf(const Analysis& a)
{
    Samples s;
    for (int n = 0; n < a.speed.size(); ++n) {
        s.t.push_back(a.timeOf(a.firstFrame + n));
        s.v.push_back(a.speed[n]);
    }
    return s;
}

// A speed pane 400 px wide showing the analysis.
struct SpeedPane {
    KeyposeDocument doc;
    SpeedPlot plot { &doc };
    explicit SpeedPane(std::shared_ptr<const Analysis> analysis)
    {
        plot.resize(400, 200);
        plot.show();
        doc.reset(std::move(analysis));
    }
};

Samples graphOf(QCPGraph* g)
{
    Samples s;
    for (auto it = g->data()->constBegin(); it != g->data()->constEnd(); ++it) {
        s.t.push_back(it->key);
        s.v.push_back(it->value);
    }
    return s;
}
} // namespace

void PlotDetailTests::speedCurveKeepsEachColumnsExtremes()
{
    SpeedPane pane(m_analysis);
    SpeedPlot& plot = pane.plot;
    const Samples raw = samplesOf(*m_analysis);
    const QCPRange range(raw.t.front(), raw.t.back());
    plot.xAxis->setRange(range);
    const int columns = 400 - TimePlot::kLeftMargin - TimePlot::kRightMargin;
    const Samples drawn = graphOf(plot.graph(0));
    // 2,396 samples in 318 columns: two points per column at most (plus the edges).
    QVERIFY2(int(drawn.t.size()) <= 2 * columns + 2, qPrintable(QString::number(drawn.t.size())));
    QVERIFY(drawn.t.size() > size_t(columns));
    // Every point drawn is a sample.
    std::map<double, double> byTime;
    for (size_t i = 0; i < raw.t.size(); ++i)
        byTime[raw.t[i]] = raw.v[i];
    for (size_t i = 0; i < drawn.t.size(); ++i) {
        const auto it = byTime.find(drawn.t[i]);
        QVERIFY(it != byTime.end());
        QCOMPARE(drawn.v[i], it->second);
    }
    // Per pixel column (by time, brute force over every sample) the extremes are drawn. A
    // sample on a column's edge may be counted in its neighbour: one column of slack.
    const auto columnOf = [&](double t) {
        return std::clamp(int(std::floor((t - range.lower) / range.size() * columns)), 0,
                          columns - 1);
    };
    std::vector<double> rawMax(columns, -1e300), rawMin(columns, 1e300);
    std::vector<double> drawnMax(columns, -1e300), drawnMin(columns, 1e300);
    for (size_t i = 0; i < raw.t.size(); ++i) {
        const int c = columnOf(raw.t[i]);
        rawMax[c] = std::max(rawMax[c], raw.v[i]);
        rawMin[c] = std::min(rawMin[c], raw.v[i]);
    }
    for (size_t i = 0; i < drawn.t.size(); ++i) {
        const int c = columnOf(drawn.t[i]);
        drawnMax[c] = std::max(drawnMax[c], drawn.v[i]);
        drawnMin[c] = std::min(drawnMin[c], drawn.v[i]);
    }
    for (int c = 0; c < columns; ++c) {
        const int a = std::max(0, c - 1), b = std::min(columns - 1, c + 1);
        const double nearMax = *std::max_element(drawnMax.begin() + a, drawnMax.begin() + b + 1);
        const double nearMin = *std::min_element(drawnMin.begin() + a, drawnMin.begin() + b + 1);
        QVERIFY2(nearMax >= rawMax[c], qPrintable(QStringLiteral("column %1 max").arg(c)));
        QVERIFY2(nearMin <= rawMin[c], qPrintable(QStringLiteral("column %1 min").arg(c)));
    }
    // The global extremes survive (what a plain stride would lose).
    QCOMPARE(*std::max_element(drawn.v.begin(), drawn.v.end()),
             *std::max_element(raw.v.begin(), raw.v.end()));
    QCOMPARE(*std::min_element(drawn.v.begin(), drawn.v.end()),
             *std::min_element(raw.v.begin(), raw.v.end()));
}

void PlotDetailTests::speedCurveZoomedInIsEverySample()
{
    SpeedPane pane(m_analysis);
    SpeedPlot& plot = pane.plot;
    const Samples raw = samplesOf(*m_analysis);
    // 1.5 s at 120 fps: 180 samples in 318 columns, so every one is drawn.
    const QCPRange range(8.0, 9.5);
    plot.xAxis->setRange(range);
    const Samples drawn = graphOf(plot.graph(0));
    Samples expected;
    for (size_t i = 0; i < raw.t.size(); ++i) {
        const bool inside = raw.t[i] >= range.lower && raw.t[i] <= range.upper;
        const bool edge = (i + 1 < raw.t.size() && raw.t[i + 1] >= range.lower && raw.t[i] < range.lower)
            || (i > 0 && raw.t[i - 1] <= range.upper && raw.t[i] > range.upper);
        if (inside || edge) {
            expected.t.push_back(raw.t[i]);
            expected.v.push_back(raw.v[i]);
        }
    }
    QCOMPARE(drawn.t.size(), expected.t.size());
    for (size_t i = 0; i < drawn.t.size(); ++i) {
        QCOMPARE(drawn.t[i], expected.t[i]);
        QCOMPARE(drawn.v[i], expected.v[i]);
    }
    // Resizing wider keeps full detail; a narrow pane decimates the same range again.
    plot.resize(120, 200);
    QVERIFY(graphOf(plot.graph(0)).t.size() < expected.t.size());
}

void PlotDetailTests::scaleSpaceDrawsTheChainsInView()
{
    KeyposeDocument doc;
    ScaleSpacePlot plot(&doc);
    plot.resize(600, 220);
    plot.show();
    doc.reset(m_analysis);
    const Analysis& a = *m_analysis;
    // Independent count: candidates with a link inside the range, or whose links straddle it.
    const auto expectedInView = [&](const QCPRange& r) {
        int n = 0;
        for (const Candidate& c : a.candidates) {
            if (c.chain.empty())
                continue;
            double lo = 1e300, hi = -1e300;
            for (const ChainLink& l : c.chain) {
                lo = std::min(lo, a.timeOf(l.frame));
                hi = std::max(hi, a.timeOf(l.frame));
            }
            n += hi >= r.lower && lo <= r.upper;
        }
        return n;
    };
    const double duration = a.timeOf(a.firstFrame + int(a.speed.size()) - 1);
    plot.xAxis->setRange(0, duration);
    QCOMPARE(plot.chainsInView(), expectedInView(plot.xAxis->range()));
    plot.xAxis->setRange(5.0, 7.0);
    const int few = plot.chainsInView();
    QCOMPARE(few, expectedInView(QCPRange(5.0, 7.0)));
    QVERIFY(few > 0 && few < int(a.candidates.size()) / 3);
    // 600 px: 518 columns hold 129 chains; the clip's chains in 2 s are drawn as lines.
    plot.replot(QCustomPlot::rpImmediateRefresh);
    QVERIFY(!plot.lastDrawDecimated());
    const QImage lines = plot.toPixmap(600, 220).toImage();
    // A pane too narrow for its chains draws them as one picture of its pixels.
    plot.resize(120, 220); // 38 columns: more than 9 chains is dense
    plot.xAxis->setRange(0, duration);
    plot.replot(QCustomPlot::rpImmediateRefresh);
    QVERIFY(int(a.candidates.size()) > 12);
    QVERIFY(plot.lastDrawDecimated());
    // The picture is not blank: coloured (viridis: blue > red or green > red) pixels inside.
    const QImage picture = plot.toPixmap(120, 220).toImage();
    int coloured = 0;
    for (int y = 0; y < picture.height(); ++y)
        for (int x = TimePlot::kLeftMargin; x < picture.width() - TimePlot::kRightMargin; ++x) {
            const QColor c = picture.pixelColor(x, y);
            coloured += std::abs(c.green() - c.red()) > 40 || std::abs(c.blue() - c.red()) > 40;
        }
    QVERIFY2(coloured > 50, qPrintable(QString::number(coloured)));
    Q_UNUSED(lines);

    // Edits update the kept keypose mask chain by chain: after two edits (one keypose removed,
    // one candidate added) the picture is the one a new pane draws with those edits from scratch.
    KeyposeEdits edits;
    const int removed = doc.keyposes().front();
    int added = -1;
    for (const Candidate& c : a.candidates)
        if (!doc.isKeypose(c.frame) && !c.chain.empty())
            added = c.frame;
    QVERIFY(added >= 0);
    edits.overrides[removed] = false;
    doc.setEdits(edits);
    plot.replot(QCustomPlot::rpImmediateRefresh);
    edits.overrides[added] = true;
    doc.setEdits(edits);
    plot.replot(QCustomPlot::rpImmediateRefresh);
    QVERIFY(plot.lastDrawDecimated());
    const QImage edited = plot.toPixmap(120, 220).toImage();
    KeyposeDocument fresh;
    ScaleSpacePlot again(&fresh);
    again.resize(120, 220);
    again.show();
    fresh.reset(m_analysis, edits);
    again.xAxis->setRange(0, duration);
    again.replot(QCustomPlot::rpImmediateRefresh);
    const QImage expected = again.toPixmap(120, 220).toImage();
    QCOMPARE(edited, expected);
    QVERIFY(edited != picture); // the edits show
}

int main(int argc, char** argv)
{
    QApplication app(argc, argv);
    PlotDetailTests tests;
    return QTest::qExec(&tests, argc, argv);
}

#include "test_plot_detail.moc"
