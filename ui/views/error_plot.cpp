#include "ui/views/error_plot.h"

#include "ui/models/keypose_document.h"

#include <QTimer>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>
#include <cmath>

namespace keypose::ui {

namespace {
const QColor kErrorColour(0xE6, 0x9F, 0x00); // orange (Okabe–Ito)

struct Result {
    Reconstruction method;
    ReconstructionError uniform;
};

Result compute(const Clip& clip, const ReconstructionSpan& span, const std::vector<int>& keys,
    const ReconstructionBase* base)
{
    Result r;
    r.method = reconstruct(clip, span, keys, base);
    r.uniform = reconstruct(
        clip, span, uniformKeyposes(span.first, span.last, r.method.error.keyposes), base)
                    .error;
    return r;
}
} // namespace

ErrorPlot::ErrorPlot(KeyposeDocument* document, QWidget* parent)
    : TimePlot(parent)
    , m_document(document)
{
    m_pool.setMaxThreadCount(1);
    yAxis->setLabel(tr("error [bh]"));
    yAxis->setTickLabelPadding(3);
    yAxis->setLabelPadding(2);
    xAxis->setTickLabels(false);
    m_curve = addGraph();
    m_curve->setName(tr("reconstruction error"));
    m_curve->setPen(QPen(kErrorColour.darker(120), 1.3));
    QColor fill = kErrorColour;
    fill.setAlpha(70);
    m_curve->setBrush(fill); // the area under e(f): the stretches not explained stand out
    m_uniformLine = new QCPItemStraightLine(this);
    m_uniformLine->setPen(QPen(palette().color(QPalette::Text), 1.0, Qt::DashLine));
    m_uniformLine->point1->setCoords(0, 0);
    m_uniformLine->point2->setCoords(1, 0);
    m_uniformLine->setVisible(false);
    yAxis->ticker()->setTickCount(3);
    // The legend in a row of its own above the curve, as the speed plot's: inset, it hid the
    // curve's right end.
    legend->setVisible(true);
    legend->setFont(QFont(font().family(), std::max(7, font().pointSize() - 1)));
    legend->setIconSize(18, 10);
    legend->setMargins(QMargins(0, 0, 0, 0));
    auto* legendRow = new QCPLayoutGrid;
    plotLayout()->insertRow(0);
    plotLayout()->addElement(0, 0, legendRow);
    plotLayout()->setRowStretchFactor(0, 0.001);
    plotLayout()->setRowSpacing(0);
    legendRow->setMargins(QMargins(kLeftMargin, 2, kRightMargin, 0));
    legendRow->addElement(0, 0, legend); // taken out of the axis rect's inset layout
    legendRow->addElement(0, 1, new QCPLayoutElement(this));
    legendRow->setColumnStretchFactor(0, 0.001);

    connect(document, &KeyposeDocument::clipChanged, this, &ErrorPlot::invalidate);
    connect(document, &KeyposeDocument::analysisChanged, this, &ErrorPlot::invalidate);
    connect(document, &KeyposeDocument::editsChanged, this, &ErrorPlot::schedule);
}

ErrorPlot::~ErrorPlot()
{
    ++m_generation;
    m_pool.waitForDone(); // the job reads the clip by shared pointer; its result is dropped
}

void ErrorPlot::setActive(bool on)
{
    m_active = on;
    if (on)
        schedule();
}

int ErrorPlot::pointCount() const
{
    return m_curve->data()->size();
}

void ErrorPlot::invalidate()
{
    m_base.reset();
    ++m_generation;
    schedule();
}

void ErrorPlot::schedule()
{
    if (!m_active || m_scheduled)
        return;
    m_scheduled = true;
    QTimer::singleShot(0, this, [this] {
        m_scheduled = false;
        recompute();
    });
}

void ErrorPlot::recompute()
{
    const std::shared_ptr<const Clip> clip = m_document->sharedClip();
    const Analysis* a = m_document->analysis();
    if (!m_active)
        return;
    if (!clip || !a || a->lastFrame < a->firstFrame) {
        show({}, {});
        return;
    }
    const ReconstructionSpan span = reconstructionSpan(*a);
    const std::vector<int> keys = m_document->keyposes();
    const long long jointFrames = (long long)span.frames() * clip->skeleton.jointCount();
    const int generation = ++m_generation;
    if (jointFrames <= m_syncLimit) {
        if (!m_base)
            m_base = std::make_shared<const ReconstructionBase>(reconstructionBase(*clip, span));
        Result r = compute(*clip, span, keys, m_base.get());
        show(std::move(r.method), r.uniform);
        return;
    }
    // A long clip: on the pane's own thread, forward kinematics of the original as it goes (a
    // kept base would cost 24 bytes per joint and frame: 320 MB for an hour at 120 fps).
    ++m_running;
    auto future = QtConcurrent::run(
        &m_pool, [clip, span, keys] { return compute(*clip, span, keys, nullptr); });
    auto* watcher = new QFutureWatcher<Result>(this);
    connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, generation] {
        --m_running;
        watcher->deleteLater();
        if (generation != m_generation)
            return; // the edits or the clip moved on
        Result r = watcher->result();
        show(std::move(r.method), r.uniform);
    });
    watcher->setFuture(future);
}

void ErrorPlot::show(Reconstruction result, ReconstructionError uniform)
{
    m_result = std::move(result);
    m_uniform = uniform;
    const Analysis* a = m_document->analysis();
    QVector<double> t, e;
    double top = 0.0;
    if (a && !m_result.curve.empty()) {
        t.reserve(int(m_result.curve.size()));
        e.reserve(int(m_result.curve.size()));
        for (std::size_t i = 0; i < m_result.curve.size(); ++i) {
            t.push_back(a->timeOf(a->firstFrame + int(i)));
            e.push_back(m_result.curve[i]);
        }
        top = m_result.error.max;
    }
    m_curve->setData(t, e, true);
    const bool figures = m_result.error.frames > 0;
    m_curve->setName(figures ? tr("reconstruction error e(f): mean %1, max %2 bh")
                                   .arg(m_result.error.mean, 0, 'f', 3)
                                   .arg(m_result.error.max, 0, 'f', 3)
                             : tr("reconstruction error"));
    m_uniformLine->setVisible(figures && std::isfinite(m_uniform.mean));
    if (figures && std::isfinite(m_uniform.mean)) {
        m_uniformLine->point1->setCoords(0, m_uniform.mean);
        m_uniformLine->point2->setCoords(1, m_uniform.mean);
        m_curve->setName(m_curve->name()
            + tr(" · uniform sampling, as many keyposes: mean %1 (dashed)")
                  .arg(m_uniform.mean, 0, 'f', 3));
        top = std::max(top, m_uniform.mean);
    }
    yAxis->setRange(0.0, std::max(top, 1e-3) * 1.1);
    queueReplot(this);
    emit curveChanged();
}

} // namespace keypose::ui
