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

ClipView::ClipView(ClipDocument* document, QWidget* parent)
    : QWidget(parent)
    , m_doc(document)
    , m_document(document->document())
    , m_playback(document->playback())
    , m_rankingModel(new RankingModel(m_document, this))
    , m_actions(new ClipActions(this, m_document->undoStack()))
{
    m_filteredMenu = new QMenu(tr("Filtered &Curves F[V,f]"), this);
    buildPanes();
    connectActions();
    rebuildFilteredMenu();
    installDialogs();

    connect(m_document, &KeyposeDocument::clipChanged, this, [this] {
        m_newClip = true; // the coming analysisChanged selects nothing
#ifdef KEYPOSE_HAVE_RENDER
        // The strip's thumbnails wait for the first frame of the new clip (docs/ui.md).
        m_waitingFirstFrame = m_document->clip() != nullptr;
        m_skeletonView->setClip(m_document->drawClip());
        m_strip->setClip(m_document->drawClip());
#endif
    });
    // After the ranking model's reset (connected first, in its constructor).
    connect(m_document, &KeyposeDocument::analysisChanged, this, &ClipView::onAnalysisChanged);
    connect(m_document, &KeyposeDocument::editsChanged, this, &ClipView::onEditsChanged);
    connect(m_document, &KeyposeDocument::truthChanged, this, &ClipView::onTruthChanged);
    connect(m_document, &KeyposeDocument::analysisChanged, this, &ClipView::updateScore);
    MethodOverlay* overlay = m_doc->methodOverlay();
    connect(overlay, &MethodOverlay::framesChanged, this, [this, overlay] {
        m_timeline->setMethodFrames(overlay->frames());
        m_speedPlot->setMethodFrames(overlay->frames(), overlay->method());
        updateScore();
    });
    connect(m_doc->annotations(), &AnnotationStore::stateChanged, this, &ClipView::updateScore);
    connect(m_playback, &PlaybackController::frameChanged, this, &ClipView::onFrameChanged);
    connect(m_playback, &PlaybackController::playingChanged, this, [this](bool on) {
        m_actions->play->setText(on ? tr("&Pause") : tr("&Play"));
        m_actions->play->setIcon(
            style()->standardIcon(on ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
    });
    connect(m_doc, &ClipDocument::clipOpened, this, &ClipView::onOpened);
    connect(m_doc, &ClipDocument::reanalysed, this, &ClipView::applyFilteredScales);
    connect(m_doc, &ClipDocument::closing, this, &ClipView::onClosing);
}

ClipView::~ClipView()
{
    if (m_doc)
        onClosing();
}

void ClipView::onClosing()
{
    // The document outlives this view or is going first: nothing of it may reach the view.
    m_document->undoStack()->disconnect(this);
    m_document->disconnect(this);
    m_doc->disconnect(this);
    m_doc->methodOverlay()->disconnect(this);
    m_doc->annotations()->disconnect(this);
    m_playback->disconnect(this);
#ifdef KEYPOSE_HAVE_RENDER
    // The views borrow the clip: detach them before it goes.
    m_skeletonView->setClip(nullptr);
    m_strip->setClip(nullptr);
#endif
    m_doc = nullptr;
}

void ClipView::installDialogs()
{
    // The document's questions, asked over this view (the document owns no widget).
    DocumentDialogs dialogs;
    dialogs.discard = [this](const QString& clipName, const QString& why) {
        const auto answer = QMessageBox::warning(this, tr("Unsaved Edits"),
            tr("The keypose edits of %1 are not saved%2.")
                .arg(clipName, why.isEmpty() ? QString() : tr(" (%1)").arg(why)),
            QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
        return answer == QMessageBox::Save   ? DiscardAnswer::Save
            : answer == QMessageBox::Discard ? DiscardAnswer::Discard
                                             : DiscardAnswer::Cancel;
    };
    dialogs.saveEditsAs = [this](const QString& start) {
        return QFileDialog::getSaveFileName(
            this, tr("Save Edits As"), start, tr("Keypose edits (*.json)"));
    };
    dialogs.findSkeleton = [this](const QString& path) {
        return QFileDialog::getOpenFileName(this,
            tr("Skeleton for %1").arg(QFileInfo(path).fileName()),
            QFileInfo(path).absolutePath(), tr("ASF skeleton (*.asf);;All files (*)"));
    };
    m_doc->setDialogs(std::move(dialogs));
}

bool ClipView::hasRenderer() const
{
    return m_skeletonView != nullptr;
}

// ---------------------------------------------------------------------------------------------
// Panes

void ClipView::buildPanes()
{
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView = new SkeletonView;
    m_viewWidget = m_skeletonView;
    connect(m_skeletonView, &SkeletonView::frameDrawn, this, [this] {
        if (m_waitingFirstFrame && m_document->clip()) {
            m_waitingFirstFrame = false;
            // Queued: listeners (screenshots, benchmarks) must not run inside paintGL. The strip's
            // thumbnails were held back so the first frame comes sooner (docs/ui.md).
            QMetaObject::invokeMethod(this, &ClipView::firstFrameDrawn, Qt::QueuedConnection);
            QMetaObject::invokeMethod(
                this,
                [this] {
                    m_strip->setKeyposes(m_document->keyposes());
                    m_strip->setCurrentFrame(m_playback->frame());
                },
                Qt::QueuedConnection);
        }
    });
    m_strip = new KeyposeStrip;
    m_stripWidget = m_strip;
    connect(m_strip, &KeyposeStrip::frameClicked, m_playback, &PlaybackController::seekFrame);
    connect(m_strip, &KeyposeStrip::contextMenuRequested, this,
            [this](int frame, const QPoint& at) {
                std::unique_ptr<QMenu> menu(frameMenu(frame, m_strip));
                menu->exec(at);
            });
#else
    auto* placeholder = new QLabel(tr("3-D view not built (keypose_render missing)"));
    placeholder->setAlignment(Qt::AlignCenter);
    m_viewWidget = placeholder;
    auto* stripPlaceholder = new QLabel(tr("keypose strip not built"));
    stripPlaceholder->setAlignment(Qt::AlignCenter);
    m_stripWidget = stripPlaceholder;
#endif
    m_viewWidget->setMinimumSize(320, 240);
    m_stripWidget->setMinimumHeight(112);

    // Ranking panel: header with edit buttons, the table, the selected candidate's u(f).
    auto* rankingPanel = new QWidget;
    auto* rankingLayout = new QVBoxLayout(rankingPanel);
    rankingLayout->setContentsMargins(4, 4, 4, 0);
    auto* header = new QHBoxLayout;
    header->addWidget(new QLabel(tr("<b>Ranking</b>")));
    header->addStretch();
    for (QAction* a : { m_actions->add, m_actions->remove, m_actions->reset }) {
        auto* b = new QToolButton;
        b->setDefaultAction(a);
        b->setToolButtonStyle(Qt::ToolButtonTextOnly);
        b->setAutoRaise(true);
        header->addWidget(b);
    }
    rankingLayout->addLayout(header);
    m_rankingView = new RankingView;
    m_rankingView->setModel(m_rankingModel);
    m_rankingView->setObjectName("rankingView");
    m_descentPlot = new DescentPlot(m_document);
    m_descentPlot->setMinimumHeight(120);
    m_rankSplitter = new QSplitter(Qt::Vertical);
    m_rankSplitter->setObjectName("rankSplitter");
    m_rankSplitter->addWidget(m_rankingView);
    m_rankSplitter->addWidget(m_descentPlot);
    m_rankSplitter->setStretchFactor(0, 3);
    m_rankSplitter->setStretchFactor(1, 1);
    rankingLayout->addWidget(m_rankSplitter, 1);
    connect(m_rankingView, &RankingView::rowSelected, this, &ClipView::onRowSelected);
    m_rankingView->setContextMenuPolicy(Qt::CustomContextMenu);
    connect(m_rankingView, &QWidget::customContextMenuRequested, this, [this](const QPoint& pos) {
        const QModelIndex index = m_rankingView->indexAt(pos);
        if (!index.isValid())
            return;
        std::unique_ptr<QMenu> menu(frameMenu(m_rankingModel->frameAt(index.row()), m_rankingView));
        menu->exec(m_rankingView->viewport()->mapToGlobal(pos));
    });
    connect(m_rankingView, &QAbstractItemView::clicked, this, [this](const QModelIndex& index) {
        // A click on the already selected row seeks again (selectionChanged would not fire).
        m_playback->seekFrame(m_rankingModel->frameAt(index.row()));
    });

    m_timeAxis = new TimeAxisGroup(this);
    m_timeline = new Timeline(m_document);
    m_speedPlot = new SpeedPlot(m_document);
    m_scalePlot = new ScaleSpacePlot(m_document);
    m_speedPlot->setMinimumHeight(110);
    m_errorPlot = new ErrorPlot(m_document);
    m_errorPlot->setObjectName("errorPlot");
    m_errorPlot->setMinimumHeight(90);
    m_errorPlot->hide();
    m_timeAxis->addPlot(m_errorPlot);
    m_scalePlot->setMinimumHeight(130);
    m_timeAxis->addPlot(m_speedPlot);
    m_timeAxis->addPlot(m_scalePlot);
    // One time window for every time pane (issue 17): the plots, the timeline and the overview
    // ask TimeAxisGroup to zoom or pan; its range comes back to all of them from here.
    m_overview = new TimeOverview(m_document);
    m_overview->hide(); // a clip at fit all looks as before the time window
    connect(m_timeAxis, &TimeAxisGroup::rangeChanged, this, &ClipView::onTimeRangeChanged);
    connect(m_timeline, &Timeline::zoomRequested, m_timeAxis, &TimeAxisGroup::zoomAbout);
    connect(m_timeline, &Timeline::panRequested, m_timeAxis, &TimeAxisGroup::panBy);
    connect(m_overview, &TimeOverview::zoomRequested, m_timeAxis, &TimeAxisGroup::zoomAbout);
    connect(m_overview, &TimeOverview::panRequested, m_timeAxis, &TimeAxisGroup::panBy);
    connect(m_overview, &TimeOverview::centreRequested, m_timeAxis, &TimeAxisGroup::centreOn);
    for (TimePlot* plot : { static_cast<TimePlot*>(m_speedPlot),
             static_cast<TimePlot*>(m_errorPlot), static_cast<TimePlot*>(m_scalePlot) })
        connect(plot, &TimePlot::seekRequested, m_playback, &PlaybackController::seekTime);
    connect(m_timeline, &Timeline::seekRequested, m_playback, &PlaybackController::seekTime);
    connect(m_scalePlot, &ScaleSpacePlot::candidateClicked, this, [this](int candidate) {
        m_rankingView->selectRow(m_rankingModel->rowOfCandidate(candidate));
    });

    m_topSplitter = new QSplitter(Qt::Horizontal);
    m_topSplitter->setObjectName("topSplitter");
    m_topSplitter->addWidget(m_viewWidget);
    m_topSplitter->addWidget(rankingPanel);
    m_topSplitter->setStretchFactor(0, 3);
    m_topSplitter->setStretchFactor(1, 1);

    m_plotSplitter = new QSplitter(Qt::Vertical);
    m_plotSplitter->setObjectName("plotSplitter");
    // The error curve shares the speed plot's splitter cell (under it, half of the cell),
    // so the splitter's saved state keeps its three panes.
    auto* speedCell = new QWidget;
    auto* speedLayout = new QVBoxLayout(speedCell);
    speedLayout->setContentsMargins(0, 0, 0, 0);
    speedLayout->setSpacing(0);
    speedLayout->addWidget(m_speedPlot, 1);
    speedLayout->addWidget(m_errorPlot, 1);
    m_plotSplitter->addWidget(speedCell);
    m_plotSplitter->addWidget(m_scalePlot);
    m_plotSplitter->addWidget(m_stripWidget);
    m_plotSplitter->setStretchFactor(0, 2);
    m_plotSplitter->setStretchFactor(1, 2);
    m_plotSplitter->setStretchFactor(2, 1);
    auto* bottom = new QWidget;
    auto* bottomLayout = new QVBoxLayout(bottom);
    bottomLayout->setContentsMargins(0, 0, 0, 0);
    bottomLayout->setSpacing(0);
    bottomLayout->addWidget(buildEvaluationBar());
    bottomLayout->addWidget(m_overview);
    bottomLayout->addWidget(m_timeline);
    connect(m_timeline, &Timeline::truthMoveRequested, m_doc, &ClipDocument::moveTruth);
    bottomLayout->addWidget(m_plotSplitter, 1);

    m_mainSplitter = new QSplitter(Qt::Vertical);
    m_mainSplitter->setObjectName("mainSplitter");
    m_mainSplitter->addWidget(m_topSplitter);
    m_mainSplitter->addWidget(bottom);
    m_mainSplitter->setStretchFactor(0, 5);
    m_mainSplitter->setStretchFactor(1, 4);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_mainSplitter);
    resetLayout();
}

void ClipView::resetLayout()
{
    m_mainSplitter->setSizes({ 400, 500 });
    m_topSplitter->setSizes({ 1000, 420 });
    m_plotSplitter->setSizes({ 170, 210, 120 });
    m_rankSplitter->setSizes({ 380, 160 });
}

void ClipView::restoreLayout(QSettings& s)
{
    for (QSplitter* sp : { m_mainSplitter, m_topSplitter, m_plotSplitter, m_rankSplitter })
        sp->restoreState(s.value("window/" + sp->objectName()).toByteArray());
    m_actions->loop->setChecked(s.value("playback/loop", true).toBool());
    m_actions->ghosts->setChecked(s.value("view/ghosts", true).toBool());
    m_actions->follow->setChecked(s.value("view/follow", false).toBool());
    m_actions->errorCurve->setChecked(s.value("view/errorCurve", false).toBool());
    m_playback->setLoop(m_actions->loop->isChecked());
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView->setGhostsVisible(m_actions->ghosts->isChecked());
    m_skeletonView->setFollowRoot(m_actions->follow->isChecked());
#endif
    m_playback->setRate(s.value("playback/speed", 1.0).toDouble());
    rebuildFilteredMenu();
}

void ClipView::saveLayout(QSettings& s) const
{
    for (QSplitter* sp : { m_mainSplitter, m_topSplitter, m_plotSplitter, m_rankSplitter })
        s.setValue("window/" + sp->objectName(), sp->saveState());
    s.setValue("playback/loop", m_actions->loop->isChecked());
    s.setValue("playback/speed", m_playback->rate());
    s.setValue("view/ghosts", m_actions->ghosts->isChecked());
    s.setValue("view/follow", m_actions->follow->isChecked());
    s.setValue("view/errorCurve", m_actions->errorCurve->isChecked());
}

void ClipView::connectActions()
{
    ClipActions* a = m_actions;
    PlaybackController* p = m_playback;
    connect(a->toggle, &QAction::triggered, this, &ClipView::toggleKeypose);
    connect(a->add, &QAction::triggered, this, &ClipView::addKeyposeAtCurrentFrame);
    connect(a->remove, &QAction::triggered, this, &ClipView::removeKeypose);
    connect(a->reset, &QAction::triggered, m_doc, &ClipDocument::resetEdits);
    connect(a->markTruth, &QAction::triggered, this, &ClipView::toggleTruthAtCurrentFrame);
    connect(a->reanalyse, &QAction::triggered, m_doc->session(), &ClipSession::reanalyse);
    connect(a->errorCurve, &QAction::toggled, this, [this](bool on) {
        m_errorPlot->setVisible(on);
        m_errorPlot->setActive(on);
        if (on)
            m_errorPlot->setCursorTime(m_speedPlot->cursorTime());
    });
    connect(a->fitAll, &QAction::triggered, this, [this] { m_timeAxis->fitAll(); });
    // Follow the playhead: Play and P turn it on, a pan by hand turns it off.
    connect(a->followPlayhead, &QAction::toggled, m_timeAxis, &TimeAxisGroup::setFollow);
    connect(m_timeAxis, &TimeAxisGroup::followChanged, a->followPlayhead, &QAction::setChecked);
    connect(p, &PlaybackController::playingChanged, this, [this](bool playing) {
        if (playing)
            m_timeAxis->setFollow(true);
    });
    connect(a->zoomIn, &QAction::triggered, this, [this] { m_timeAxis->zoom(1.5); });
    connect(a->zoomOut, &QAction::triggered, this, [this] { m_timeAxis->zoom(1 / 1.5); });
#ifdef KEYPOSE_HAVE_RENDER
    connect(a->frameSkeleton, &QAction::triggered, m_skeletonView, &SkeletonView::frameSkeleton);
    connect(a->ghosts, &QAction::toggled, m_skeletonView, &SkeletonView::setGhostsVisible);
    connect(a->follow, &QAction::toggled, m_skeletonView, &SkeletonView::setFollowRoot);
#endif
    connect(a->resetLayout, &QAction::triggered, this, &ClipView::resetLayout);
    connect(a->play, &QAction::triggered, p, &PlaybackController::togglePlaying);
    connect(a->stepBack, &QAction::triggered, p, [p] { p->step(-1); });
    connect(a->stepForward, &QAction::triggered, p, [p] { p->step(1); });
    connect(a->previousKeypose, &QAction::triggered, p, [p] { p->jumpKeypose(-1); });
    connect(a->nextKeypose, &QAction::triggered, p, [p] { p->jumpKeypose(1); });
    connect(a->goStart, &QAction::triggered, p, &PlaybackController::goStart);
    connect(a->goEnd, &QAction::triggered, p, &PlaybackController::goEnd);
    connect(a->faster, &QAction::triggered, p, &PlaybackController::faster);
    connect(a->slower, &QAction::triggered, p, &PlaybackController::slower);
    connect(a->loop, &QAction::toggled, p, &PlaybackController::setLoop);
}

// ---------------------------------------------------------------------------------------------
// Opening

void ClipView::onOpened()
{
    // A new clip, before the document seeks its first frame.
    const Analysis* a = m_document->analysis();
    m_timeAxis->setClip(std::max(1, a->frames - 1) / a->fps, a->fps);
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView->frameSkeleton();
#endif
    applyFilteredScales();
#ifndef KEYPOSE_HAVE_RENDER
    QMetaObject::invokeMethod(this, &ClipView::firstFrameDrawn, Qt::QueuedConnection);
#endif
}

// ---------------------------------------------------------------------------------------------
// Selection: the ranking view's selected row is the one selection; the plots show it.

void ClipView::showSelection(int candidate)
{
    m_selectedCandidate = candidate;
    m_speedPlot->setSelectedCandidate(candidate);
    m_scalePlot->setSelectedCandidate(candidate);
    m_descentPlot->setSelectedCandidate(candidate);
}

void ClipView::onRowSelected(int row)
{
    const int candidate
        = row >= 0 ? m_rankingModel->index(row, 0).data(RankingModel::CandidateRole).toInt() : -1;
    m_selectedFrame = row >= 0 ? m_rankingModel->frameAt(row) : -1;
    showSelection(candidate);
    if (row >= 0 && !m_restoringSelection)
        m_playback->seekFrame(m_rankingModel->frameAt(row));
}

void ClipView::onAnalysisChanged()
{
    // The model was reset, which clears the view's selection without a selection signal. A new
    // clip selects nothing; a re-analysis keeps the selected frame if it still has a row.
    const int frame = m_selectedFrame;
    m_selectedFrame = -1;
    showSelection(-1);
    m_rankingView->clearSelection();
    if (frame >= 0 && !m_newClip) {
        m_restoringSelection = true;
        m_rankingView->selectRow(m_rankingModel->rowOfFrame(frame));
        m_restoringSelection = false;
    }
    m_newClip = false;
}

// ---------------------------------------------------------------------------------------------
// Edits

QMenu* ClipView::frameMenu(int frame, QWidget* parent)
{
    auto* menu = new QMenu(parent);
    menu->addAction(tr("Go to Frame %1").arg(frame), this,
                    [this, frame] { m_playback->seekFrame(frame); });
    const bool keypose = m_document->isKeypose(frame);
    QAction* toggle = menu->addAction(keypose ? tr("Remove Keypose") : tr("Make Keypose"), this,
                                      [this, frame, keypose] {
                                          if (m_document->analysis())
                                              m_document->undoStack()->push(new SetKeyposeCommand(
                                                  m_document, frame, !keypose));
                                      });
    toggle->setEnabled(m_document->analysis() != nullptr);
    if (m_frameMenuExtender) {
        menu->addSeparator();
        m_frameMenuExtender(*menu, frame);
    }
    return menu;
}

void ClipView::toggleKeypose()
{
    if (!m_document->analysis())
        return;
    const int row = m_rankingView->selectedRow();
    const int frame = row >= 0 ? m_rankingModel->frameAt(row) : m_playback->frame();
    m_document->undoStack()->push(
        new SetKeyposeCommand(m_document, frame, !m_document->isKeypose(frame)));
}

void ClipView::addKeyposeAtCurrentFrame()
{
    if (!m_document->analysis())
        return;
    const int frame = m_playback->frame();
    if (m_document->isKeypose(frame)) {
        emit m_doc->statusMessage(tr("Frame %1 is already a keypose").arg(frame), 3000);
        return;
    }
    m_document->undoStack()->push(new SetKeyposeCommand(m_document, frame, true));
    // Select the new keypose's row so K/Delete act on it next.
    m_rankingView->selectRow(m_rankingModel->rowOfFrame(frame));
}

void ClipView::removeKeypose()
{
    if (!m_document->analysis())
        return;
    const int current = m_playback->frame();
    const int row = m_rankingView->selectedRow();
    int frame = row >= 0 ? m_rankingModel->frameAt(row) : current;
    if (!m_document->isKeypose(frame))
        frame = current;
    if (!m_document->isKeypose(frame)) {
        emit m_doc->statusMessage(tr("No keypose selected or at frame %1").arg(current), 3000);
        return;
    }
    m_document->undoStack()->push(new SetKeyposeCommand(m_document, frame, false));
}

void ClipView::onEditsChanged()
{
    updateScore();
#ifdef KEYPOSE_HAVE_RENDER
    const std::vector<int>& keys = m_document->keyposes();
    if (!m_waitingFirstFrame)
        m_strip->setKeyposes(keys);
#endif
    updateGhostKeys(true);
    m_actions->reset->setEnabled(!m_document->edits().empty());
}

void ClipView::onFrameChanged(int frame)
{
    const double t = m_document->analysis() ? m_document->analysis()->timeOf(frame) : 0.0;
#ifdef KEYPOSE_HAVE_RENDER
    m_skeletonView->setFrame(frame);
    m_strip->setCurrentFrame(frame);
#endif
    m_speedPlot->setCursorTime(t);
    if (m_errorPlot->isVisible()) // a hidden pane gets the cursor when it is shown
        m_errorPlot->setCursorTime(t);
    m_scalePlot->setCursorTime(t);
    m_timeline->setCursorTime(t);
    m_overview->setCursorTime(t);
    // Playing with follow on pages the window along; a jump out of view shows the frame.
    m_timeAxis->showPlayhead(t, m_playback->isPlaying());
}

void ClipView::onTimeRangeChanged()
{
    const QCPRange r = m_timeAxis->range();
    m_timeline->setRange(r.lower, r.upper);
    m_overview->setSpan(r.lower, r.upper);
    m_overview->setVisible(m_document->analysis() && !m_timeAxis->window().showsAll());
    updateGhostKeys();
}

void ClipView::updateGhostKeys(bool always)
{
    // Ghosts only for the keyposes inside the time window (issue 17): zoomed in, the 3-D view
    // shows the poses the panes show; at fit all every keypose, as before. Handed on only when
    // the set changes (a new set rebuilds the view's ghost layer).
    std::vector<int> keys;
    if (const Analysis* a = m_document->analysis()) {
        const QCPRange r = m_timeAxis->range();
        for (int frame : m_document->keyposes())
            if (r.contains(a->timeOf(frame)))
                keys.push_back(frame);
    }
    if (keys == m_ghostKeys && !always)
        return;
    m_ghostKeys = std::move(keys);
#ifdef KEYPOSE_HAVE_RENDER
    // A clip with more keyposes than the view's limit (an hour's thousands, where 48 ghosts
    // within ±10 s overlap into a cloud) keeps the kLongClipGhosts nearest the playhead; a
    // clip with fewer shows them all, as before.
    m_skeletonView->setMaxGhosts(int(m_document->keyposes().size()) > SkeletonView::kMaxGhosts
            ? kLongClipGhosts
            : SkeletonView::kMaxGhosts);
    m_skeletonView->setKeyposeFrames(m_ghostKeys);
#endif
}

// ---------------------------------------------------------------------------------------------
// Pictures

void ClipView::paintViewInto(QImage& image, QWidget* top) const
{
#ifdef KEYPOSE_HAVE_RENDER
    if (m_skeletonView && m_skeletonView->isVisible()) {
        const QImage view = m_skeletonView->grabFramebuffer();
        if (!view.isNull()) {
            QPainter painter(&image);
            painter.drawImage(
                QRect(m_skeletonView->mapTo(top, QPoint(0, 0)), m_skeletonView->size()), view);
        }
    }
#else
    Q_UNUSED(image);
    Q_UNUSED(top);
#endif
}

ExportCamera ClipView::exportCamera() const
{
    ExportCamera camera;
#ifdef KEYPOSE_HAVE_RENDER
    const QMatrix4x4 view = m_skeletonView->viewMatrix();
    std::copy(view.constData(), view.constData() + 16, camera.viewMatrix);
    camera.fovYDegrees = m_skeletonView->fovYDegrees();
    camera.valid = true;
#endif
    return camera;
}

} // namespace keypose::ui
