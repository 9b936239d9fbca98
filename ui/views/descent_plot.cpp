#include "ui/views/descent_plot.h"

#include "ui/models/keypose_document.h"
#include "ui/views/time_plot.h"

namespace keypose::ui {

DescentPlot::DescentPlot(KeyposeDocument* document, QWidget* parent)
    : QCustomPlot(parent), m_document(document)
{
    const QPalette pal = palette();
    const QColor text = pal.color(QPalette::Text);
    setBackground(pal.base());
    plotLayout()->insertRow(0);
    m_title = new QCPTextElement(this, QString(), QFont(font().family(), font().pointSize()));
    m_title->setTextColor(text);
    plotLayout()->addElement(0, 0, m_title);
    xAxis->setLabel(tr("scale f [Hz]"));
    yAxis->setLabel(tr("u(f)"));
    xAxis->setScaleType(QCPAxis::stLogarithmic);
    QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
    for (double f : {0.2, 0.5, 1.0, 2.0, 4.0, 8.0})
        ticker->addTick(f, QString::number(f));
    xAxis->setTicker(ticker);
    xAxis->setSubTicks(false);
    xAxis->setRange(0.18, 9.0);
    for (QCPAxis* axis : {xAxis, yAxis}) {
        axis->setBasePen(QPen(text));
        axis->setTickPen(QPen(text));
        axis->setSubTickPen(QPen(text));
        axis->setTickLabelColor(text);
        axis->setLabelColor(text);
        QColor grid = text;
        grid.setAlphaF(0.12);
        axis->grid()->setPen(QPen(grid, 1, Qt::DotLine));
    }
    yAxis->ticker()->setTickCount(3);
    m_graph = addGraph();
    m_graph->setPen(QPen(selectedColour(), 1.8));
    m_graph->setBrush(QColor(0x00, 0x72, 0xB2, 40));
    m_graph->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, 4));
    connect(document, &KeyposeDocument::analysisChanged, this, [this] {
        m_candidate = -1;
        rebuild();
    });
    rebuild();
}

void DescentPlot::setSelectedCandidate(int candidate)
{
    m_candidate = candidate;
    rebuild();
}

void DescentPlot::rebuild()
{
    const Analysis* a = m_document->analysis();
    QVector<double> f, u;
    if (a && m_candidate >= 0 && m_candidate < int(a->candidates.size())) {
        const Candidate& c = a->candidates[m_candidate];
        // Links are in scale order (fine to coarse); the graph wants ascending f.
        for (auto it = c.chain.rbegin(); it != c.chain.rend(); ++it) {
            f.push_back(it->hz);
            u.push_back(it->u);
        }
        m_title->setText(tr("u(f) of candidate #%1 · frame %2 · U = %3")
                             .arg(c.rank)
                             .arg(c.frame)
                             .arg(c.intensity, 0, 'f', 2));
        xAxis->setRange(std::min(a->params.fmin, a->params.fmax) / 1.12,
                        std::max(a->params.fmin, a->params.fmax) * 1.12);
    } else {
        m_title->setText(tr("u(f): select a candidate in the ranking"));
    }
    m_graph->setData(f, u, true);
    double top = 0.0;
    for (double v : u)
        top = std::max(top, v);
    yAxis->setRange(0.0, top > 0 ? top * 1.1 : 1.0);
    queueReplot(this);
}

}  // namespace keypose::ui
