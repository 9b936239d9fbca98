// The clip view's evaluation bar (issue 8: the ground truth's score and category, "Compare
// with" another method) and its View ▸ Filtered Curves F[V,f] menu.
#include "ui/session/clip_view.h"
#include "core/model/error.h"
#include "ui/commands/keypose_commands.h"
#include "ui/commands/truth_commands.h"
#include "ui/models/keypose_document.h"
#include "ui/models/ranking_model.h"
#include "ui/session/annotation_store.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_session.h"
#include "ui/session/clip_document.h"
#include "ui/session/playback_controller.h"
#include "ui/views/descent_plot.h"
#include "ui/views/error_plot.h"
#include "ui/views/method_overlay.h"
#include "ui/views/ranking_view.h"
#include "ui/views/scale_space_plot.h"
#include "ui/views/speed_plot.h"
#include "ui/views/time_overview.h"
#include "ui/views/timeline.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/views/keypose_strip.h"
#include "ui/views/skeleton_view.h"
#endif

#include <QAction>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QMessageBox>
#include <QPainter>
#include <QSettings>
#include <QSplitter>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>
#include <algorithm>
#include <memory>
#include <cmath>

namespace keypose::ui {

namespace {

// Scales offered as F[V,f] overlays; each maps to the analysis' nearest scale.
const double kOverlayHz[] = { 8.0, 4.0, 2.0, 1.0, 0.5, 0.2 };

// Categories offered for a new ground truth (the paper's Table 4, and "unknown").
const char* const kTruthCategories[]
    = { "unknown", "walk", "punch", "charleston", "nishimonai", "tsugaru-jinku", "other" };

} // namespace

// ---------------------------------------------------------------------------------------------
// Ground truth and the method switch (issue 8)

QWidget* ClipView::buildEvaluationBar()
{
    auto* bar = new QWidget;
    bar->setObjectName("evaluationBar");
    auto* row = new QHBoxLayout(bar);
    row->setContentsMargins(6, 2, 6, 2);
    m_scoreLabel = new QLabel;
    m_scoreLabel->setObjectName("truthScore");
    m_scoreLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    row->addWidget(m_scoreLabel);
    row->addSpacing(12);
    row->addWidget(new QLabel(tr("Ground truth category:")));
    m_categoryCombo = new QComboBox;
    m_categoryCombo->setObjectName("truthCategory");
    for (const char* c : kTruthCategories)
        m_categoryCombo->addItem(QString::fromLatin1(c));
    m_categoryCombo->setToolTip(tr("The motion category of the ground truth (T marks a frame)"));
    row->addWidget(m_categoryCombo);
    // A truth with marks changes its category as one undoable edit (issue 15: it was locked
    // after the first mark); without marks the box is the template of the first one.
    connect(m_categoryCombo, &QComboBox::activated, this, [this] {
        const std::optional<GroundTruth>& truth = m_document->truth();
        const std::string category = m_categoryCombo->currentText().toStdString();
        if (truth && truth->category != category)
            m_document->undoStack()->push(new SetTruthCategoryCommand(m_document, category));
    });
    row->addStretch();
    row->addWidget(new QLabel(tr("Compare with:")));
    m_methodCombo = new QComboBox;
    m_methodCombo->setObjectName("compareMethod");
    m_methodCombo->addItem(tr("none"), QString());
    for (const KeyposeMethod* m : MethodOverlay::comparable())
        m_methodCombo->addItem(QString::fromStdString(m->name), QString::fromStdString(m->name));
    m_methodCombo->setToolTip(tr("Show another method's keyposes (default parameters) as a "
                                 "second row of markers on the timeline and the speed plot"));
    row->addWidget(m_methodCombo);
    connect(m_methodCombo, &QComboBox::currentIndexChanged, this, [this](int index) {
        const QString name = m_methodCombo->itemData(index).toString();
        QSettings().setValue("view/compareMethod", name);
        m_doc->methodOverlay()->setMethod(name);
    });
    const int saved = m_methodCombo->findData(QSettings().value("view/compareMethod").toString());
    m_methodCombo->setCurrentIndex(std::max(0, saved));
    m_doc->methodOverlay()->setMethod(m_methodCombo->currentData().toString());
    updateScore();
    return bar;
}

void ClipView::setCompareMethod(const QString& name)
{
    const int index = m_methodCombo->findData(name);
    m_methodCombo->setCurrentIndex(std::max(0, index));
}

QString ClipView::scoreText() const
{
    if (!m_document->analysis())
        return {};
    QString text = tr("%1 kp").arg(m_document->keyposes().size());
    const std::optional<GroundTruth>& truth = m_document->truth();
    const int marks = truth ? int(truth->frames.size()) : 0;
    if (marks == 0)
        return text + tr(" · no ground truth (T marks the current frame)");
    text += tr(" · truth %1").arg(marks);
    if (const std::optional<Score> score = m_doc->truthScore())
        text += tr(" · P %1  R %2  F %3")
                    .arg(score->precision, 0, 'f', 2)
                    .arg(score->recall, 0, 'f', 2)
                    .arg(score->f, 0, 'f', 2);
    else
        text += tr(" · mark one more frame to score");
    // The compared method's score on the same truth, beside the adaptive one's (issue 15).
    const MethodOverlay* overlay = m_doc->methodOverlay();
    const std::vector<int>& other = overlay->frames();
    if (m_doc->truthScore() && !overlay->method().isEmpty() && !other.empty()) {
        try {
            const Score s = scoreKeyposes(other, truth->frames, truth->scoreOptions());
            text += tr(" · %1: P %2  R %3  F %4")
                        .arg(overlay->method())
                        .arg(s.precision, 0, 'f', 2)
                        .arg(s.recall, 0, 'f', 2)
                        .arg(s.f, 0, 'f', 2);
        } catch (const AnalysisError&) {
        }
    }
    const AnnotationStore* store = m_doc->annotations();
    if (store->hasUnsaved(AnnotationKind::Truth)
        && !store->lastError(AnnotationKind::Truth).isEmpty())
        text += tr(" · not saved");
    return text;
}

void ClipView::updateScore()
{
    if (!m_scoreLabel)
        return;
    m_scoreLabel->setText(scoreText());
    const AnnotationStore* store = m_doc->annotations();
    const QString where = store->location(AnnotationKind::Truth);
    const QString error = store->lastError(AnnotationKind::Truth);
    m_scoreLabel->setToolTip(error.isEmpty()
            ? (where.isEmpty() ? QString() : tr("Ground truth: %1").arg(where))
            : tr("Ground truth not saved: %1").arg(error));
}

void ClipView::onTruthChanged()
{
    const std::optional<GroundTruth>& truth = m_document->truth();
    if (truth) {
        // An existing truth says its category; a new one takes the combo's.
        if (m_categoryCombo->findText(QString::fromStdString(truth->category)) < 0)
            m_categoryCombo->addItem(QString::fromStdString(truth->category));
        m_categoryCombo->setCurrentText(QString::fromStdString(truth->category));
    }
    updateScore();
}

void ClipView::toggleTruthAtCurrentFrame()
{
    m_doc->toggleTruthAt(m_playback->frame(), m_categoryCombo->currentText().toStdString());
}

// ---------------------------------------------------------------------------------------------
// F[V,f] overlays

void ClipView::rebuildFilteredMenu()
{
    const QStringList checked = QSettings().value("view/filtered").toStringList();
    m_filteredMenu->clear();
    for (double hz : kOverlayHz) {
        QAction* a = m_filteredMenu->addAction(tr("near %1 Hz").arg(hz));
        a->setCheckable(true);
        a->setData(hz);
        a->setChecked(checked.contains(QString::number(hz)));
        connect(a, &QAction::toggled, this, [this] {
            QStringList on;
            for (QAction* x : m_filteredMenu->actions())
                if (x->isChecked())
                    on << QString::number(x->data().toDouble());
            QSettings().setValue("view/filtered", on);
            applyFilteredScales();
        });
    }
    applyFilteredScales();
}

void ClipView::applyFilteredScales()
{
    const Analysis* a = m_document->analysis();
    std::vector<double> hz;
    for (QAction* x : m_filteredMenu->actions()) {
        if (!x->isChecked() || !a || a->scales.empty())
            continue;
        // The analysis' own scale nearest (in log f) to the menu's value.
        const double want = x->data().toDouble();
        double best = a->scales.front().hz;
        for (const ScaleLevel& level : a->scales)
            if (std::fabs(std::log(level.hz / want)) < std::fabs(std::log(best / want)))
                best = level.hz;
        if (std::find(hz.begin(), hz.end(), best) == hz.end())
            hz.push_back(best);
    }
    m_speedPlot->setFilteredScales(hz);
}

} // namespace keypose::ui
