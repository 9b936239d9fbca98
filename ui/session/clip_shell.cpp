#include "ui/session/clip_shell.h"

#include "core/keypose/analysis.h"
#include "ui/dialogs/clip_health_dialog.h"
#include "ui/models/keypose_document.h"
#include "ui/session/bvh_export.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_document.h"
#include "ui/session/clip_session.h"
#include "ui/session/clip_view.h"
#include "ui/session/annotation_store.h"
#include "ui/session/playback_controller.h"

#include <QAction>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMainWindow>
#include <QMenu>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QStatusBar>
#include <QStyle>
#include <QToolBar>
#include <QToolButton>
#include <cmath>

namespace keypose::ui {

ClipShell::ClipShell(QMainWindow* host, ClipDocument* document, ClipView* view)
    : QObject(host)
    , m_host(host)
    , m_doc(document)
    , m_view(view)
{
    ClipActions* a = m_view->clipActions();
    connect(a->save, &QAction::triggered, this, &ClipShell::saveEdits);
    connect(a->saveAs, &QAction::triggered, this, &ClipShell::saveEditsAs);
    connect(a->exportKeyposes, &QAction::triggered, this, &ClipShell::showExportDialog);
    connect(a->info, &QAction::triggered, this, &ClipShell::showClipInfo);
    buildStatusBar();
    connectDocument();
    updateEnabled();
    updateFrameLabel();
}

ClipShell::~ClipShell()
{
    // The document's parts may outlive this body: nothing of theirs may reach it.
    if (!m_doc)
        return;
    m_doc->document()->disconnect(this);
    m_doc->session()->disconnect(this);
    m_doc->annotations()->disconnect(this);
    m_doc->playback()->disconnect(this);
    m_doc->disconnect(this);
}

void ClipShell::fillFileMenu(QMenu* file)
{
    m_view->clipActions()->fillFileMenu(file);
    // The clip as BVH, the keyposes as keyframes (what the user sees: edits applied).
    KeyposeDocument* doc = m_doc->document();
    m_bvhExport = new BvhExportMenu(m_host, file, [this, doc] {
        return BvhExportSource { doc->sharedClip(), m_doc->session()->clipPath(), doc->keyposes() };
    });
    for (auto signal : { &KeyposeDocument::clipChanged, &KeyposeDocument::analysisChanged,
             &KeyposeDocument::editsChanged })
        connect(doc, signal, m_bvhExport, &BvhExportMenu::updateEnabled);
}

void ClipShell::fillToolBar(QToolBar* bar)
{
    ClipActions* a = m_view->clipActions();
    a->fillToolBar(bar);
    bar->addSeparator();
    m_speedCombo = new QComboBox;
    m_speedCombo->setObjectName("playbackSpeed");
    m_speedCombo->setToolTip(tr("Playback speed ([ and ])"));
    m_speedCombo->setFocusPolicy(Qt::NoFocus);
    for (double s : PlaybackController::kRates)
        m_speedCombo->addItem(QStringLiteral("%1×").arg(s), s);
    m_speedCombo->setCurrentIndex(3);
    PlaybackController* playback = m_doc->playback();
    connect(m_speedCombo, &QComboBox::activated, this,
        [this, playback](int i) { playback->setRate(m_speedCombo->itemData(i).toDouble()); });
    bar->addWidget(m_speedCombo);
    for (QAction* t : { a->loop, a->follow, a->ghosts }) {
        bar->addAction(t);
        if (auto* button = qobject_cast<QToolButton*>(bar->widgetForAction(t)))
            button->setToolButtonStyle(Qt::ToolButtonTextOnly);
    }
    auto* spacer = new QWidget;
    spacer->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
    bar->addWidget(spacer);
    m_clipInfo = new QLabel;
    m_clipInfo->setObjectName("clipInfo");
    m_clipInfo->setContentsMargins(8, 0, 8, 0);
    bar->addWidget(m_clipInfo);
    // The rate the playback already has (restored settings).
    emit playback->rateChanged(playback->rate());
    updateClipInfo();
}

void ClipShell::buildStatusBar()
{
    QStatusBar* status = m_host->statusBar();
    m_progress = new QProgressBar;
    m_progress->setObjectName("jobProgress");
    m_progress->setRange(0, 0); // busy until the analysis reports a fraction
    m_progress->setMaximumWidth(200);
    m_progress->hide();
    m_cancelButton = new QToolButton;
    m_cancelButton->setObjectName("cancelJob");
    m_cancelButton->setText(tr("Cancel"));
    m_cancelButton->setToolTip(tr("Stop opening or analysing; the clip shown stays"));
    m_cancelButton->hide();
    connect(m_cancelButton, &QToolButton::clicked, m_doc->session(), &ClipSession::cancel);
    m_frameLabel = new QLabel;
    m_frameLabel->setObjectName("frameReadout");
    m_frameLabel->setMinimumWidth(220);
    m_warningsButton = new QToolButton;
    m_warningsButton->setObjectName("clipWarnings");
    m_warningsButton->setAutoRaise(true);
    m_warningsButton->setIcon(m_host->style()->standardIcon(QStyle::SP_MessageBoxWarning));
    m_warningsButton->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    m_warningsButton->hide();
    connect(m_warningsButton, &QToolButton::clicked, this, &ClipShell::showClipInfo);
    status->addPermanentWidget(m_warningsButton);
    status->addPermanentWidget(m_progress);
    status->addPermanentWidget(m_cancelButton);
    // The background export's own progress and Cancel (it may run beside an analysis).
    m_exportProgress = new QProgressBar;
    m_exportProgress->setObjectName("exportProgress");
    m_exportProgress->setMaximumWidth(160);
    m_exportProgress->setFormat(tr("Export %v/%m"));
    m_exportProgress->hide();
    m_exportCancel = new QToolButton;
    m_exportCancel->setObjectName("cancelExport");
    m_exportCancel->setText(tr("Cancel Export"));
    m_exportCancel->setToolTip(tr("Stop exporting before the next picture"));
    m_exportCancel->hide();
    connect(m_exportCancel, &QToolButton::clicked, m_doc, &ClipDocument::cancelExport);
    status->addPermanentWidget(m_exportProgress);
    status->addPermanentWidget(m_exportCancel);
    status->addPermanentWidget(m_frameLabel);
}

void ClipShell::connectDocument()
{
    ClipSession* session = m_doc->session();
    AnnotationStore* store = m_doc->annotations();
    PlaybackController* playback = m_doc->playback();
    connect(m_doc, &ClipDocument::clipReady, this, &ClipShell::onClipReady);
    connect(m_doc, &ClipDocument::exportProgress, this, [this](int done, int total) {
        m_exportProgress->setRange(0, total);
        m_exportProgress->setValue(done);
    });
    connect(m_doc, &ClipDocument::exportFinished, this,
        [this](const QStringList& files, const QString& error, bool cancelled) {
            m_exportProgress->hide();
            m_exportCancel->hide();
            const QString dir = QDir::toNativeSeparators(m_exportSettings.dir);
            if (cancelled) {
                m_host->statusBar()->showMessage(
                    tr("Export cancelled (%n file(s) written)", nullptr, int(files.size())), 6000);
                return;
            }
            if (error.isEmpty()) {
                m_host->statusBar()->showMessage(
                    tr("Exported %1 file(s) to %2").arg(files.size()).arg(dir), 6000);
                return;
            }
            // Reported from the event loop, never from a command: the status bar keeps it and
            // a notice that does not block says it once (no modal dialog).
            m_lastMessage = tr("Export failed: %1").arg(error);
            m_host->statusBar()->showMessage(m_lastMessage);
            if (!m_interactive)
                return;
            if (!m_exportNotice) {
                m_exportNotice = new QMessageBox(
                    QMessageBox::Warning, tr("Export failed"), {}, QMessageBox::Close, m_host);
                m_exportNotice->setObjectName("exportNotice");
                m_exportNotice->setModal(false);
                m_exportNotice->setWindowModality(Qt::NonModal);
                m_exportNotice->setAttribute(Qt::WA_DeleteOnClose);
            }
            m_exportNotice->setText(
                tr("The keyposes could not be exported to %1: %2").arg(dir, error));
            m_exportNotice->show();
        });

    connect(session, &ClipSession::started, this, [this](const QString& what) {
        m_progress->setRange(0, 0);
        m_progress->show();
        m_cancelButton->show();
        m_host->statusBar()->showMessage(what);
    });
    connect(session, &ClipSession::progress, this, [this](double fraction, const QString& step) {
        if (fraction < 0) {
            m_progress->setRange(0, 0);
        } else {
            m_progress->setRange(0, 1000);
            m_progress->setValue(int(std::lround(fraction * 1000)));
        }
        m_progress->setFormat(step);
        m_progress->setToolTip(step);
    });
    connect(session, &ClipSession::finished, this, [this] {
        m_progress->hide();
        m_cancelButton->hide();
    });
    connect(session, &ClipSession::cancelled, this,
        [this] { m_host->statusBar()->showMessage(tr("Cancelled"), 3000); });
    connect(session, &ClipSession::opened, this, [this] {
        m_saveFailureShown = false;
        if (m_saveNotice)
            m_saveNotice->close();
    });

    connect(store, &AnnotationStore::saveFailed, this,
        [this](AnnotationKind kind, const QString& error) {
            if (kind == AnnotationKind::Edits)
                onSaveFailed(error);
        });
    connect(store, &AnnotationStore::stateChanged, this, &ClipShell::titleChanged);
    connect(m_doc->document(), &KeyposeDocument::editsChanged, this, [this] {
        updateClipInfo();
        emit titleChanged();
    });
    connect(m_doc->document(), &KeyposeDocument::clipChanged, this, &ClipShell::updateEnabled);
    connect(playback, &PlaybackController::frameChanged, this, &ClipShell::updateFrameLabel);
    connect(playback, &PlaybackController::rateChanged, this, [this](double rate) {
        if (m_speedCombo) {
            int best = 0;
            for (int i = 0; i < m_speedCombo->count(); ++i)
                if (std::fabs(m_speedCombo->itemData(i).toDouble() - rate)
                    < std::fabs(m_speedCombo->itemData(best).toDouble() - rate))
                    best = i;
            m_speedCombo->setCurrentIndex(best);
        }
        updateFrameLabel();
    });
}

void ClipShell::restoreSettings(QSettings& s)
{
    m_exportSettings.dir = s.value("export/dir").toString();
    m_exportSettings.size = s.value("export/size", QSize(320, 320)).toSize();
    m_exportSettings.transparent = s.value("export/transparent", false).toBool();
    m_exportSettings.sideView = s.value("export/sideView", true).toBool();
    m_exportSettings.sheet = s.value("export/sheet", true).toBool();
}

void ClipShell::saveSettings(QSettings& s) const
{
    s.setValue("export/dir", m_exportSettings.dir);
    s.setValue("export/size", m_exportSettings.size);
    s.setValue("export/transparent", m_exportSettings.transparent);
    s.setValue("export/sideView", m_exportSettings.sideView);
    s.setValue("export/sheet", m_exportSettings.sheet);
}

// ---------------------------------------------------------------------------------------------
// The clip's state

void ClipShell::onClipReady()
{
    const Clip* c = m_doc->document()->clip();
    const Analysis* a = m_doc->document()->analysis();
    const size_t warnings = c->warnings.size() + a->warnings.size();
    // The badge also shows when roles were guessed (stand-ins, by structure, generic mode).
    const bool guessed = clipHealthNeedsAttention(*a);
    m_warningsButton->setVisible(m_shown && (warnings > 0 || guessed));
    m_warningsButton->setText(
        warnings > 0 ? tr("%n warning(s)", nullptr, int(warnings)) : tr("Roles guessed"));
    m_warningsButton->setToolTip(tr("Clip information: how Keypose read this clip (Ctrl+I)"));
    updateClipInfo();
    updateEnabled();
    updateFrameLabel();
    emit titleChanged();
}

void ClipShell::setIndicatorsShown(bool on)
{
    m_shown = on;
    m_frameLabel->setVisible(on);
    if (!on)
        m_warningsButton->hide();
    else if (m_doc->document()->analysis())
        onClipReady();
}

QString ClipShell::clipTitle() const
{
    const Clip* c = m_doc->document()->clip();
    if (!c)
        return tr("No clip");
    if (m_doc->session()->clipPath().isEmpty())
        return tr("Demo walk (generated)");
    return QString::fromStdString(c->name());
}

bool ClipShell::hasUnsavedEdits() const
{
    return m_doc->document()->clip() && m_doc->annotations()->hasUnsaved(AnnotationKind::Edits);
}

void ClipShell::updateEnabled()
{
    const bool open = m_doc->document()->clip() != nullptr;
    ClipActions* a = m_view->clipActions();
    for (QAction* x : { a->save, a->saveAs, a->exportKeyposes })
        x->setEnabled(open);
}

void ClipShell::updateClipInfo()
{
    if (!m_clipInfo)
        return;
    const KeyposeDocument* doc = m_doc->document();
    const Analysis* a = doc->analysis();
    if (!doc->clip() || !a) {
        m_clipInfo->setText(tr("no clip"));
        return;
    }
    const QString name = m_doc->session()->clipPath().isEmpty()
        ? tr("demo walk")
        : QString::fromStdString(doc->clip()->name());
    m_clipInfo->setText(tr("%1 · %2 fps · %3 fr · %4 kp")
                            .arg(name)
                            .arg(a->fps, 0, 'g', 4)
                            .arg(a->frames)
                            .arg(doc->keyposes().size()));
    m_clipInfo->setToolTip(tr("%1 candidates, %2 clusters; analysed in %3 ms")
                               .arg(a->candidates.size())
                               .arg(a->clustering.count)
                               .arg(a->timings.total, 0, 'f', 0));
}

void ClipShell::updateFrameLabel()
{
    const KeyposeDocument* doc = m_doc->document();
    const Analysis* a = doc->analysis();
    if (!doc->clip() || !a) {
        m_frameLabel->clear();
        return;
    }
    const int frame = m_doc->playback()->frame();
    m_frameLabel->setText(tr("frame %1 / %2 · %3 s · %4×")
                              .arg(frame)
                              .arg(a->frames - 1)
                              .arg(a->timeOf(frame), 0, 'f', 3)
                              .arg(m_doc->playback()->rate()));
}

void ClipShell::showMessage(const QString& title, const QString& text, bool error)
{
    m_lastMessage = text;
    if (!m_interactive) {
        m_host->statusBar()->showMessage(text, 8000);
        return;
    }
    if (error)
        QMessageBox::critical(m_host, title, text);
    else
        QMessageBox::warning(m_host, title, text);
}

// ---------------------------------------------------------------------------------------------
// Saving

void ClipShell::onSaveFailed(const QString& error)
{
    const QString where = QDir::toNativeSeparators(m_doc->annotations()->location(AnnotationKind::Edits));
    const QString text = tr("Edits not saved: %1").arg(error);
    m_lastMessage = text;
    m_host->statusBar()->showMessage(text);
    emit titleChanged();
    // Said once per clip in a notice that does not block (never a dialog from a command); the
    // title's "*" and the status bar keep saying it. Each later edit retries.
    if (!m_interactive || m_saveFailureShown)
        return;
    m_saveFailureShown = true;
    if (!m_saveNotice) {
        m_saveNotice = new QMessageBox(
            QMessageBox::Warning, tr("Edits not saved"), {}, QMessageBox::Close, m_host);
        m_saveNotice->setObjectName("saveNotice");
        m_saveNotice->setModal(false);
        m_saveNotice->setWindowModality(Qt::NonModal);
        QPushButton* retry = m_saveNotice->addButton(tr("&Retry"), QMessageBox::AcceptRole);
        QPushButton* saveAs = m_saveNotice->addButton(tr("Save &As…"), QMessageBox::ActionRole);
        // Clicks close the box first; the actions run from the event loop afterwards.
        connect(retry, &QPushButton::clicked, this, [this] {
            QMetaObject::invokeMethod(this, &ClipShell::saveEdits, Qt::QueuedConnection);
        });
        connect(saveAs, &QPushButton::clicked, this, [this] {
            QMetaObject::invokeMethod(this, &ClipShell::saveEditsAs, Qt::QueuedConnection);
        });
    }
    m_saveNotice->setText(tr("Your keypose edits could not be saved to %1: %2.\n\nThey are kept "
                             "in memory while the clip is open, and saving is tried again after "
                             "each edit.")
                              .arg(where, error));
    m_saveNotice->show();
}

bool ClipShell::saveEdits()
{
    if (!m_doc->document()->clip())
        return false;
    if (m_doc->session()->clipPath().isEmpty())
        return saveEditsAs();
    return m_doc->annotations()->save(AnnotationKind::Edits);
}

bool ClipShell::saveEditsAs()
{
    if (!m_doc->document()->clip())
        return false;
    const QString start = m_doc->session()->clipPath().isEmpty()
        ? QDir::homePath() + "/demo.keypose.json"
        : m_doc->annotations()->location(AnnotationKind::Edits);
    const QString path = QFileDialog::getSaveFileName(
        m_host, tr("Save Edits As"), start, tr("Keypose edits (*.json)"));
    if (path.isEmpty())
        return false;
    try {
        m_doc->annotations()->saveCopy(path);
    } catch (const std::exception& e) {
        showMessage(tr("Edits not saved"), tr("Could not write %1: %2").arg(path, e.what()), true);
        return false;
    }
    m_host->statusBar()->showMessage(tr("Edits saved to %1").arg(path), 5000);
    emit titleChanged();
    return true;
}

// ---------------------------------------------------------------------------------------------
// Dialogs

void ClipShell::showExportDialog()
{
    if (!m_doc->document()->clip())
        return;
    ExportSettings initial = m_exportSettings;
    const QString path = m_doc->session()->clipPath();
    if (initial.dir.isEmpty())
        initial.dir = path.isEmpty() ? QDir::homePath() + "/keyposes"
                                     : QFileInfo(path).absolutePath() + "/"
                + QFileInfo(path).completeBaseName() + "_keyposes";
    ExportDialog dialog(
        initial, int(m_doc->document()->keyposes().size()), m_view->hasRenderer(), m_host);
    if (dialog.exec() != QDialog::Accepted)
        return;
    startExport(dialog.settings());
    emit exportSettingsChanged();
}

void ClipShell::startExport(const ExportSettings& settings)
{
    m_exportSettings = settings;
    try {
        m_doc->startExport(settings, m_view->exportCamera());
    } catch (const std::exception& e) {
        showMessage(tr("Export failed"), QString::fromStdString(e.what()), true);
        return;
    }
    if (!m_doc->isExporting())
        return; // it ended at once (no threaded GL)
    m_exportProgress->setRange(0, int(m_doc->document()->keyposes().size()));
    m_exportProgress->setValue(0);
    m_exportProgress->show();
    m_exportCancel->show();
    m_host->statusBar()->showMessage(
        tr("Exporting to %1…").arg(QDir::toNativeSeparators(settings.dir)));
}

void ClipShell::showClipInfo()
{
    const KeyposeDocument* doc = m_doc->document();
    const Analysis* a = doc->analysis();
    const Clip* c = doc->clip();
    if (!c || !a)
        return;
    const QString path = m_doc->session()->clipPath();
    ClipFacts facts;
    facts.append({ tr("File"), path.isEmpty() ? tr("generated") : path });
    if (!m_doc->session()->asfPath().isEmpty())
        facts.append({ tr("Skeleton file"), m_doc->session()->asfPath() });
    facts.append({ tr("Frames"),
        tr("%1 at %2 fps (%3 s), analysed %4–%5")
            .arg(a->frames)
            .arg(a->fps)
            .arg((a->frames - 1) / a->fps, 0, 'f', 2)
            .arg(a->firstFrame)
            .arg(a->lastFrame) });
    facts.append({ tr("Joints"), QString::number(c->skeleton.jointCount()) });
    facts.append(clipFileFacts(*c)); // what the reader found (FBX: takes, unit, up axis)
    facts.append({ tr("Keyposes"),
        tr("%1 automatic of %2 candidates (%3 clusters), %4 after edits")
            .arg(a->keyposes.size())
            .arg(a->candidates.size())
            .arg(a->clustering.count)
            .arg(doc->keyposes().size()) });
    const AnnotationStore* store = m_doc->annotations();
    facts.append({ tr("Edits file"),
        path.isEmpty() ? tr("none (generated clip)")
                       : store->location(AnnotationKind::Edits)
                + (store->isFallback(AnnotationKind::Edits)
                          ? tr(" (per-user: the clip's folder is read-only)")
                                       : QString()) });
    // The dialog is closed before the mapping is stored and the clip re-analysed: nothing is
    // saved behind a modal dialog.
    showClipHealth(
        m_host, *c, *a,
        [this](const RoleMapping& mapping) {
            if (m_applyMapping)
                m_applyMapping(mapping);
        },
        facts);
}

} // namespace keypose::ui
