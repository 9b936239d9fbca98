// The clip window's data paths (issue 9, "The clip window"), each a bug reproduced first on the
// 1,400-line MainWindow: a parameter change or re-analysis while a clip opens, edits made while
// a clip loads, a stale sidecar on re-open, the autosave's clean index and its dialog inside
// push(), the plots' selection after a model reset, superseded and abandoned analyses. Real
// clips (bvh/07_01.bvh, bvh/07_02.bvh) copied into temporary folders; long variants are made at
// test time by repeating a clip's frames. Needs a GL context: run under Xvfb (label "gl").
#include "core/formats/clip_loader.h"
#include "core/keypose/edits.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "core/kinematics/upright.h"
#include "core/kinematics/role_mapping_store.h"
#include "tests/qt_test_support.h"
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/models/ranking_model.h"
#include "ui/session/clip_session.h"
#include "ui/session/clip_view.h"
#include "ui/session/annotation_store.h"
#include "ui/session/playback_controller.h"
#include "ui/views/descent_plot.h"
#include "ui/views/ranking_view.h"
#include "ui/views/scale_space_plot.h"
#include "ui/views/speed_plot.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QAction>
#include <QApplication>
#include <QFile>
#include <QMenu>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QSettings>
#include <QScopeGuard>
#include <QSignalSpy>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QThread>
#include <QThreadPool>
#include <QTimer>
#include <QToolButton>
#include <QUndoStack>
#include <QtTest>
#include <unistd.h>

using namespace keypose;
using namespace keypose::ui;

namespace {

QString copyMocap(const QTemporaryDir& dir, const QString& relative)
{
    const QString source = QDir(keypose::test::mocapDir()).filePath(relative);
    const QString target = dir.filePath(QFileInfo(relative).fileName());
    QFile::remove(target);
    return QFile::copy(source, target) ? target : QString();
}

// A long clip derived at test time: the MOTION lines of `relative` repeated `times` times.
QString repeatedClip(const QTemporaryDir& dir, const QString& relative, int times)
{
    QFile in(QDir(keypose::test::mocapDir()).filePath(relative));
    if (!in.open(QIODevice::ReadOnly))
        return {};
    const QList<QByteArray> lines = in.readAll().split('\n');
    QByteArray head, motion;
    int frames = 0;
    bool inMotion = false;
    for (const QByteArray& line : lines) {
        if (inMotion) {
            if (!line.trimmed().isEmpty()) {
                motion += line + '\n';
                ++frames;
            }
        } else if (line.startsWith("Frames:")) {
            head += "Frames: " + QByteArray::number(frames) + '\n'; // patched below
        } else {
            head += line + '\n';
            inMotion = line.startsWith("Frame Time:");
        }
    }
    head.replace("Frames: 0\n", "Frames: " + QByteArray::number(frames * times) + '\n');
    const QString path = dir.filePath(QStringLiteral("long.bvh"));
    QFile out(path);
    if (!out.open(QIODevice::WriteOnly))
        return {};
    out.write(head);
    for (int i = 0; i < times; ++i)
        out.write(motion);
    return path;
}

// Parameters that make the analysis of repeatedClip(..., 40) take seconds: about 440 scales
// instead of 72.
Params slowParams()
{
    Params p;
    p.rf = 0.99;
    p.fmin = 0.1;
    return p;
}

bool waitReady(MainWindow& w, QSignalSpy& ready, QSignalSpy& failed, int ms = 60000)
{
    return QTest::qWaitFor([&] { return !ready.isEmpty() || !failed.isEmpty(); }, ms)
        && !ready.isEmpty() && !w.clipDocument()->session()->isBusy();
}

bool openAndWait(MainWindow& w, const QString& path)
{
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(path);
    return waitReady(w, ready, failed);
}

// Shows 07_01, then starts opening 07_02 (returned; empty if 07_01 did not open).
QString openSecondWhileFirstShown(MainWindow& w, const QTemporaryDir& dir)
{
    if (!openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))))
        return {};
    const QString b = copyMocap(dir, QStringLiteral("bvh/07_02.bvh"));
    w.openClip(b);
    return b;
}

// Blocks the UI thread (no events) until the thread pool has no running job: the worker has
// finished and its result waits in the event queue.
bool waitWorkerDoneWithoutEvents(int ms = 60000)
{
    QElapsedTimer clock;
    clock.start();
    while (QThreadPool::globalInstance()->activeThreadCount() > 0) {
        if (clock.elapsed() > ms)
            return false;
        QThread::msleep(5);
    }
    return true;
}

// An automatic keypose other than `notThis`.
int otherKeypose(const KeyposeDocument& doc, int notThis)
{
    for (int f : doc.keyposes())
        if (f != notThis)
            return f;
    return -1;
}

} // namespace

class TestClipWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
    void init() { QSettings().clear(); }
    void paramsWhileOpeningKeepTheOpen();
    void reanalyseWhileOpeningKeepsTheOpen();
    void reopenReadsTheSidecarWhenApplied();
    void editsWhileLoadingAreNotLostSilently();
    void autosaveAfterPushCleanIndexCurrent();
    void failedSaveOpensNoDialogInsidePush();
    void plotsFollowSelectionAfterReset();
    void closingCancelsTheAnalysis();
    void openWhileLoadingSupersedes();
    void discardPromptAnswers();
    void progressAndCancel();
    void recentFilesRoundTrip();
    void dropOpensAClip();
    void settingsRoundTrip();
    void readOnlyFolderUsesThePerUserStore();
    void roleMappingSetOnceAppliesToTheSameSkeleton();
    void droppedFolderOpensALibrary();
    void drawClipComesWithTheAnalysis();
    void backgroundExportWritesTheSameFiles();
    void failedExportOpensNoDialog();
    void exportToARealReadOnlyFolder();
    void closingDuringAnExportStopsIt();
    void speedLegendHidesNoData();
    void sidecarChangedOutsideIsMergedNotErased();
};

// setParams() captured the open clip and superseded the open that was still loading.
void TestClipWindow::paramsWhileOpeningKeepTheOpen()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    const QString b = openSecondWhileFirstShown(w, dir);
    QVERIFY(!b.isEmpty());
    ready.clear(); // the first clip's
    Params p = w.params();
    p.k = 2.0; // Mojena's constant, kept in Analysis::params
    w.setParams(p);
    QVERIFY(waitReady(w, ready, failed));
    QCOMPARE(w.clipDocument()->session()->clipPath(), b);
    QCOMPARE(w.clipDocument()->document()->analysis()->params.k, 2.0);
    QCOMPARE(
        QFileInfo(QString::fromStdString(w.clipDocument()->document()->clip()->name())).fileName(),
        QStringLiteral("07_02.bvh"));
}

void TestClipWindow::reanalyseWhileOpeningKeepsTheOpen()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    const QString b = openSecondWhileFirstShown(w, dir);
    QVERIFY(!b.isEmpty());
    ready.clear(); // the first clip's
    auto* reanalyse = w.findChild<QAction*>(QStringLiteral("actionReanalyse"));
    QVERIFY(reanalyse);
    reanalyse->trigger();
    QVERIFY(waitReady(w, ready, failed));
    QCOMPARE(w.clipDocument()->session()->clipPath(), b);
    QCOMPARE(w.clipDocument()->document()->analysis()->frames,
        int(w.clipDocument()->document()->clip()->motion.frameCount()));
}

// Re-opening the clip that is open: an edit made after the worker read the sidecar but before
// the result was applied was dropped from the document, and the next edit overwrote it on disk.
void TestClipWindow::reopenReadsTheSidecarWhenApplied()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, a));
    KeyposeDocument* doc = w.clipDocument()->document();
    const int first = doc->keyposes().front();
    w.clipDocument()->playback()->seekFrame(first);
    w.clipView()->removeKeypose();
    QVERIFY(QTest::qWaitFor([&] { return !w.clipShell()->hasUnsavedEdits(); }, 5000));

    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(a);
    QVERIFY(waitWorkerDoneWithoutEvents());
    const int second = otherKeypose(*doc, first);
    QVERIFY(second >= 0);
    w.clipDocument()->playback()->seekFrame(second);
    w.clipView()->removeKeypose(); // made while the re-open's result waits to be applied
    QVERIFY(waitReady(w, ready, failed));
    const std::map<int, bool> both { { first, false }, { second, false } };
    QCOMPARE(doc->edits().overrides, both);
    QVERIFY(QTest::qWaitFor([&] { return !w.clipShell()->hasUnsavedEdits(); }, 5000));
    QCOMPARE(loadEdits(w.clipDocument()->annotations()->location(AnnotationKind::Edits).toStdString()).overrides, both);
}

// An edit that cannot be stored (the sidecar path is a folder), made while another clip loads:
// the open replaced the document without asking. Now the prompt comes when the result lands.
void TestClipWindow::editsWhileLoadingAreNotLostSilently()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
    QTemporaryDir dir;
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    QVERIFY(QDir().mkpath(QString::fromStdString(sidecarPath(a.toStdString()))));
    MainWindow w;
    w.setInteractive(true);
    // Answers every modal message box with Cancel (the prompt) or its default (the rest).
    int prompts = 0;
    QTimer answerer;
    answerer.setInterval(20);
    connect(&answerer, &QTimer::timeout, this, [&] {
        if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
            if (QAbstractButton* cancel = box->button(QMessageBox::Cancel)) {
                ++prompts;
                cancel->click();
            } else {
                box->accept();
            }
        }
    });
    answerer.start();
    QVERIFY(openAndWait(w, a));
    const QString b = copyMocap(dir, QStringLiteral("bvh/07_02.bvh"));
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(b); // nothing unsaved yet: no prompt
    QCOMPARE(prompts, 0);
    const int frame = w.clipDocument()->document()->keyposes().front();
    w.clipDocument()->playback()->seekFrame(frame);
    w.clipView()->removeKeypose(); // cannot be stored
    QVERIFY(QTest::qWaitFor([&] { return !w.clipDocument()->session()->isBusy(); }, 60000));
    QTest::qWait(200);
    QCOMPARE(prompts, 1);
    QCOMPARE(w.clipDocument()->session()->clipPath(), a); // Cancel kept the clip and its edit
    QVERIFY(!w.clipDocument()->document()->isKeypose(frame));
    QVERIFY(w.clipShell()->hasUnsavedEdits());
}

// The autosave ran inside push() (redo → editsChanged → save → setClean): the clean index was
// the one before the edit, so the stack said "modified" after the save and "clean" after undo.
void TestClipWindow::autosaveAfterPushCleanIndexCurrent()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    QUndoStack* stack = w.clipDocument()->document()->undoStack();
    QSignalSpy saved(&w, &MainWindow::editsSaved);
    w.clipDocument()->playback()->seekFrame(w.clipDocument()->document()->keyposes().front());
    w.clipView()->removeKeypose();
    QVERIFY(QTest::qWaitFor([&] { return !saved.isEmpty(); }, 5000));
    QCOMPARE(stack->index(), 1);
    QCOMPARE(stack->cleanIndex(), 1);
    QVERIFY(!w.isWindowModified());
    stack->undo();
    QVERIFY(QTest::qWaitFor([&] { return saved.count() == 2; }, 5000));
    QCOMPARE(stack->cleanIndex(), 0);
    QVERIFY(loadEdits(w.clipDocument()->annotations()->location(AnnotationKind::Edits).toStdString()).empty());
}

// A failed autosave opened a modal dialog inside push(); its event loop could let a finishing
// load clear the stack mid-push. Now: no dialog from a command; the edit is kept and shown.
void TestClipWindow::failedSaveOpensNoDialogInsidePush()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    QVERIFY(QDir().mkpath(QString::fromStdString(sidecarPath(a.toStdString()))));
    MainWindow w;
    w.setInteractive(true);
    bool pushing = false, modalInPush = false, modalLater = false;
    QTimer watcher;
    watcher.setInterval(10);
    connect(&watcher, &QTimer::timeout, this, [&] {
        if (QWidget* modal = QApplication::activeModalWidget()) {
            (pushing ? modalInPush : modalLater) = true;
            modal->close();
        }
    });
    watcher.start();
    QVERIFY(openAndWait(w, a)); // says (modally) that the stored edits could not be read
    QTest::qWait(100);
    modalLater = false;
    const int frame = w.clipDocument()->document()->keyposes().front();
    w.clipDocument()->playback()->seekFrame(frame);
    pushing = true;
    w.clipView()->removeKeypose();
    pushing = false;
    QTest::qWait(300); // the queued save runs and fails
    QVERIFY2(!modalInPush, "a modal dialog ran inside QUndoStack::push()");
    QVERIFY2(!modalLater, "a failed autosave opened a modal dialog");
    QVERIFY(!w.clipDocument()->document()->isKeypose(frame));
    QVERIFY(w.clipShell()->hasUnsavedEdits());
    QVERIFY(w.isWindowModified());
    QVERIFY2(w.lastMessage().contains(QStringLiteral("not")), qPrintable(w.lastMessage()));
    // The notice does not block, and its Retry stores the edit once the folder is free.
    QMessageBox* notice = w.clipShell()->saveNotice();
    QVERIFY(notice && notice->isVisible() && !notice->isModal());
    QVERIFY(QDir(QString::fromStdString(sidecarPath(a.toStdString()))).removeRecursively());
    QSignalSpy saved(&w, &MainWindow::editsSaved);
    QAbstractButton* retry = nullptr;
    for (QAbstractButton* b : notice->buttons())
        if (b->text().remove('&') == QStringLiteral("Retry"))
            retry = b;
    QVERIFY(retry);
    retry->click();
    QVERIFY(saved.wait(5000));
    QVERIFY(!w.isWindowModified());
    QCOMPARE(loadEdits(sidecarPath(a.toStdString())).overrides,
        (std::map<int, bool> { { frame, false } }));
}

// The ranking model's reset cleared the view's selection without a selection signal, so the
// plots kept ringing the old candidate.
void TestClipWindow::plotsFollowSelectionAfterReset()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    auto* descent = w.findChild<DescentPlot*>();
    QVERIFY(descent);
    auto shown = [&] {
        const int row = w.clipView()->rankingView()->selectedRow();
        return row < 0
            ? -1
            : w.clipView()->rankingModel()->index(row, 0).data(RankingModel::CandidateRole).toInt();
    };
    // Every pane rings what the table selects.
    auto consistent = [&] {
        const int c = shown();
        return w.clipView()->speedPlot()->selectedCandidate() == c
            && w.clipView()->scaleSpacePlot()->selectedCandidate() == c
            && descent->selectedCandidate() == c;
    };
    w.clipView()->rankingView()->selectRow(2);
    QVERIFY(shown() >= 0);
    QVERIFY(consistent());

    // Re-analyse with other parameters: the plots show what the table shows.
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    Params p = w.params();
    p.fmin = 0.3;
    w.setParams(p);
    QVERIFY(waitReady(w, ready, failed));
    QVERIFY2(consistent(),
        qPrintable(QStringLiteral("table %1, speed %2, scale space %3")
                       .arg(shown())
                       .arg(w.clipView()->speedPlot()->selectedCandidate())
                       .arg(w.clipView()->scaleSpacePlot()->selectedCandidate())));

    // Another clip: nothing is selected anywhere.
    w.clipView()->rankingView()->selectRow(1);
    QVERIFY(shown() >= 0);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_02.bvh"))));
    QCOMPARE(shown(), -1);
    QCOMPARE(w.clipView()->speedPlot()->selectedCandidate(), -1);
    QCOMPARE(w.clipView()->scaleSpacePlot()->selectedCandidate(), -1);
    QCOMPARE(descent->selectedCandidate(), -1);
}

// Closing the window while a long clip is analysed: the analysis ran to its end in a process
// without a window. Now the window cancels it (AnalyzeControl::cancel) and the pool is idle at
// once. Its full analysis takes about a second on a quiet machine (about 50,700 frames at 440
// scales; at 12,700 frames the faster engine of issue 18 finished within the old 300 ms wait).
void TestClipWindow::closingCancelsTheAnalysis()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString longClip = repeatedClip(dir, QStringLiteral("bvh/07_01.bvh"), 160);
    QVERIFY(!longClip.isEmpty());
    auto* w = new MainWindow;
    w->setInteractive(false);
    w->setParams(slowParams());
    w->openClip(longClip);
    QTest::qWait(100); // the worker is reading or analysing
    QVERIFY(w->clipDocument()->session()->isBusy());
    delete w;
    // The destructor waited for the cancelled job: the pool's thread is only returning.
    QElapsedTimer clock;
    clock.start();
    const bool idle = QThreadPool::globalInstance()->waitForDone(100);
    QThreadPool::globalInstance()->waitForDone();
    QVERIFY2(idle,
        qPrintable(
            QStringLiteral("the analysis ran on for %1 ms without a window").arg(clock.elapsed())));
}

// Opening a clip while another still loads: the later one is shown, the earlier one's analysis
// is cancelled (never applied, the pool soon idle).
void TestClipWindow::openWhileLoadingSupersedes()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    w.setParams(slowParams());
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    w.openClip(repeatedClip(dir, QStringLiteral("bvh/07_01.bvh"), 160));
    // The first (160-fold) is still loading when the second is asked for. (It waited 200 ms here: on a
    // quiet machine the engine now reads and analyses the 40-fold clip in less, so the first
    // was shown and the test failed.)
    QTest::qWait(20);
    QVERIFY2(ready.isEmpty() && w.clipDocument()->session()->isBusy(),
        "the first clip loaded before the second was asked");
    w.openClip(a);
    QVERIFY(waitReady(w, ready, failed));
    QCOMPARE(w.clipDocument()->session()->clipPath(), a);
    QVERIFY2(QThreadPool::globalInstance()->waitForDone(20000), "the superseded analysis ran on");
    QTest::qWait(100);
    QCOMPARE(ready.count(), 1);
    QCOMPARE(w.clipDocument()->session()->clipPath(), a);
    QCOMPARE(w.clipDocument()->document()->analysis()->frames,
        int(w.clipDocument()->document()->clip()->motion.frameCount()));
}

// The Save / Discard / Cancel answer is injectable: each answer does what it says.
void TestClipWindow::discardPromptAnswers()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
    QTemporaryDir dir;
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    const QString blocker = QString::fromStdString(sidecarPath(a.toStdString()));
    QVERIFY(QDir().mkpath(blocker)); // the sidecar cannot be written
    const QString b = copyMocap(dir, QStringLiteral("bvh/07_02.bvh"));
    MainWindow w;
    w.setInteractive(false);
    DiscardAnswer answer = DiscardAnswer::Cancel;
    QStringList asked;
    w.clipDocument()->setDiscardPrompt([&](const QString& clip, const QString& why) {
        asked << clip + QStringLiteral(": ") + why;
        return answer;
    });
    QVERIFY(openAndWait(w, a));
    QVERIFY(asked.isEmpty()); // nothing to ask about
    const int frame = w.clipDocument()->document()->keyposes().front();
    w.clipDocument()->playback()->seekFrame(frame);
    w.clipView()->removeKeypose();
    QVERIFY(QTest::qWaitFor([&] { return !w.lastMessage().isEmpty(); }, 5000));

    // Cancel: nothing starts, the edit stays.
    w.openClip(b);
    QCOMPARE(asked.size(), 1);
    QVERIFY2(asked.first().startsWith(QStringLiteral("07_01.bvh: ")), qPrintable(asked.first()));
    QVERIFY(!w.clipDocument()->session()->isBusy());
    QCOMPARE(w.clipDocument()->session()->clipPath(), a);
    QVERIFY(!w.clipDocument()->document()->isKeypose(frame));

    // Save while the store still fails: the clip stays (nothing lost).
    answer = DiscardAnswer::Save;
    w.openClip(b);
    QCOMPARE(asked.size(), 2);
    QVERIFY(!w.clipDocument()->session()->isBusy());
    QCOMPARE(w.clipDocument()->session()->clipPath(), a);

    // Once the store can take them, the edits are written before the other clip opens (the
    // flush before asking succeeds: no question).
    QVERIFY(QDir(blocker).removeRecursively());
    QVERIFY(openAndWait(w, b));
    QCOMPARE(asked.size(), 2);
    QCOMPARE(
        loadEdits(blocker.toStdString()).overrides, (std::map<int, bool> { { frame, false } }));

    // Discard: the demo clip's edits (it has no store) go, and the clip opens.
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.clipDocument()->openDemo();
    QVERIFY(waitReady(w, ready, failed));
    QVERIFY(w.clipDocument()->session()->clipPath().isEmpty());
    w.clipDocument()->playback()->seekFrame(w.clipDocument()->document()->keyposes().front());
    w.clipView()->removeKeypose();
    QVERIFY(w.clipShell()->hasUnsavedEdits());
    answer = DiscardAnswer::Discard;
    QVERIFY(openAndWait(w, a));
    QCOMPARE(asked.size(), 3);
    QCOMPARE(w.clipDocument()->session()->clipPath(), a);
}

// Cancel stops the analysis of a long clip (the pool is idle soon after), the clip shown stays,
// and the progress seen on the way was real: fractions in [0, 1], never going back.
void TestClipWindow::progressAndCancel()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    w.setParams(slowParams());
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    const QString shown = w.clipDocument()->session()->clipPath();
    QSignalSpy progress(w.clipDocument()->session(), &ClipSession::progress);
    QSignalSpy ready(&w, &MainWindow::clipReady);
    w.openClip(repeatedClip(dir, QStringLiteral("bvh/07_01.bvh"), 160));
    auto* bar = w.findChild<QProgressBar*>(QStringLiteral("jobProgress"));
    auto* cancel = w.findChild<QToolButton*>(QStringLiteral("cancelJob"));
    QVERIFY(bar && cancel);
    QVERIFY(QTest::qWaitFor(
        [&] {
            for (const QList<QVariant>& p : progress)
                if (p.first().toDouble() > 0.0)
                    return true;
            return false;
        },
        60000));
    QVERIFY(!bar->isHidden() && !cancel->isHidden());
    QCOMPARE(bar->maximum(), 1000);
    cancel->click();
    QVERIFY(!w.clipDocument()->session()->isBusy());
    QVERIFY(bar->isHidden());
    QVERIFY2(QThreadPool::globalInstance()->waitForDone(20000), "the cancelled analysis ran on");
    QTest::qWait(100);
    QVERIFY(ready.isEmpty());
    QCOMPARE(w.clipDocument()->session()->clipPath(), shown);
    double last = -1.0;
    for (const QList<QVariant>& p : progress) {
        const double f = p.first().toDouble();
        QVERIFY(f <= 1.0);
        if (f >= 0.0) {
            QVERIFY2(f >= last, qPrintable(QStringLiteral("%1 after %2").arg(f).arg(last)));
            last = f;
        }
    }
}

// File ▸ Open Recent lists the opened clips, newest first, in a new window too; its entries
// open the clip.
void TestClipWindow::recentFilesRoundTrip()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
    // The list is per user (one settings file for this whole test process, and it outlives a
    // run): start it empty, so clips opened by earlier tests are not in it (seen in CI: 3 entries).
    QSettings().remove(QStringLiteral("recentFiles"));
    QSettings().remove(QStringLiteral("library/recent"));
    QTemporaryDir dir;
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    const QString b = copyMocap(dir, QStringLiteral("bvh/07_02.bvh"));
    {
        MainWindow w;
        w.setInteractive(false);
        QVERIFY(openAndWait(w, a));
        QVERIFY(openAndWait(w, b));
        QVERIFY(openAndWait(w, a));
    }
    MainWindow w;
    w.setInteractive(false);
    QMenu* recent = nullptr;
    for (QMenu* m : w.findChildren<QMenu*>())
        if (m->title().contains(QStringLiteral("Recent")))
            recent = m;
    QVERIFY(recent);
    QStringList listed;
    for (QAction* x : recent->actions())
        if (!x->data().toString().isEmpty() && QFileInfo(x->data().toString()).isFile())
            listed << x->data().toString();
    QCOMPARE(
        listed, (QStringList { QFileInfo(a).absoluteFilePath(), QFileInfo(b).absoluteFilePath() }));
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    recent->actions().at(1)->trigger();
    QVERIFY(waitReady(w, ready, failed));
    QCOMPARE(QFileInfo(w.clipDocument()->session()->clipPath()).absoluteFilePath(),
        QFileInfo(b).absoluteFilePath());
}

// Dropping a clip file opens it; other files are refused at the drag.
void TestClipWindow::dropOpensAClip()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    MainWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QMimeData text;
    text.setUrls({ QUrl::fromLocalFile(dir.filePath(QStringLiteral("notes.txt"))) });
    QDragEnterEvent refused(QPoint(10, 10), Qt::CopyAction, &text, Qt::LeftButton, {});
    QApplication::sendEvent(&w, &refused);
    QVERIFY(!refused.isAccepted());
    QMimeData clip;
    clip.setUrls({ QUrl::fromLocalFile(a) });
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &clip, Qt::LeftButton, {});
    QApplication::sendEvent(&w, &enter);
    QVERIFY(enter.isAccepted());
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &clip, Qt::LeftButton, {});
    QApplication::sendEvent(&w, &drop);
    QVERIFY(waitReady(w, ready, failed));
    QCOMPARE(w.clipDocument()->session()->clipPath(), a);
}

// What the window keeps in QSettings comes back in a new window; a stored parameter that no
// longer parses falls back to the default.
void TestClipWindow::settingsRoundTrip()
{
    Params p;
    p.k = 2.4;
    p.fmin = 0.25;
    {
        MainWindow w;
        w.setParams(p);
        w.clipDocument()->playback()->setRate(0.5);
        w.findChild<QAction*>(QStringLiteral("actionLoop"))->setChecked(false);
        w.findChild<QAction*>(QStringLiteral("actionGhosts"))->setChecked(false);
        w.findChild<QSplitter*>(QStringLiteral("topSplitter"))->setSizes({ 700, 300 });
    }
    {
        MainWindow w;
        QCOMPARE(w.params().k, 2.4);
        QCOMPARE(w.params().fmin, 0.25);
        QCOMPARE(w.clipDocument()->playback()->rate(), 0.5);
        QVERIFY(!w.findChild<QAction*>(QStringLiteral("actionLoop"))->isChecked());
        QVERIFY(!w.clipDocument()->playback()->loops());
        QVERIFY(!w.findChild<QAction*>(QStringLiteral("actionGhosts"))->isChecked());
        const QList<int> sizes = w.findChild<QSplitter*>(QStringLiteral("topSplitter"))->sizes();
        QCOMPARE(sizes.size(), 2);
        QVERIFY2(sizes[0] > sizes[1], "the splitter's proportions came back");
    }
    QSettings().setValue(QStringLiteral("params/k"), QStringLiteral("not a number"));
    MainWindow w;
    QCOMPARE(w.params().k, Params {}.k);
    QCOMPARE(w.params().fmin, 0.25);
}

// A clip whose folder cannot take a sidecar keeps its edits in the per-user store, without a
// dialog, and gets them back on reopen. (Root ignores permissions: the probe says "read-only".)
void TestClipWindow::readOnlyFolderUsesThePerUserStore()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir, perUser;
    const QString a = copyMocap(dir, QStringLiteral("bvh/07_01.bvh"));
    const QString folder = QFileInfo(a).absolutePath();
    auto readOnly = [folder](const std::string& f) { return QString::fromStdString(f) != folder; };
    std::map<int, bool> expected;
    {
        MainWindow w;
        w.setInteractive(true);
        w.clipDocument()->annotations()->setHome(makeFolderHome(perUser.path(), readOnly));
        bool modal = false;
        QTimer watcher;
        connect(&watcher, &QTimer::timeout, this, [&] {
            if (QWidget* m = QApplication::activeModalWidget()) {
                modal = true;
                m->close();
            }
        });
        watcher.start(10);
        QVERIFY(openAndWait(w, a));
        const int frame = w.clipDocument()->document()->keyposes().front();
        w.clipDocument()->playback()->seekFrame(frame);
        w.clipView()->removeKeypose();
        QVERIFY(QTest::qWaitFor([&] { return !w.clipShell()->hasUnsavedEdits(); }, 5000));
        QVERIFY(!modal);
        QVERIFY(!w.isWindowModified());
        QVERIFY(!w.clipShell()->saveNotice() || !w.clipShell()->saveNotice()->isVisible());
        QVERIFY(w.clipDocument()->annotations()->location(AnnotationKind::Edits).startsWith(perUser.path()));
        QVERIFY(!QFileInfo::exists(QString::fromStdString(sidecarPath(a.toStdString()))));
        expected = { { frame, false } };
        QCOMPARE(
            loadEdits(w.clipDocument()->annotations()->location(AnnotationKind::Edits).toStdString()).overrides, expected);
    }
    MainWindow again;
    again.setInteractive(false);
    again.clipDocument()->annotations()->setHome(makeFolderHome(perUser.path(), readOnly));
    QVERIFY(openAndWait(again, a));
    QCOMPARE(again.clipDocument()->document()->edits().overrides, expected);
}

// Issue 10: a mapping set for one clip (Clip ▸ Info) is remembered for its skeleton and applied
// to a second clip of the same skeleton, and not to a clip of another skeleton.
void TestClipWindow::roleMappingSetOnceAppliesToTheSameSkeleton()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    const int finger = static_cast<int>(Role::LFinger);
    const std::string before = w.clipDocument()->document()->analysis()->roleJoints[finger];
    QCOMPARE(before, std::string("lIndex1"));
    // The store lives in the (test-mode) per-user folder: forget the mapping whatever happens.
    RoleMappingStore store(
        QStandardPaths::writableLocation(QStandardPaths::AppDataLocation).toStdString());
    const std::string signature = skeletonSignature(w.clipDocument()->document()->clip()->skeleton);
    auto forget = qScopeGuard([&] { store.remember(signature, {}); });

    w.applyRoleMapping({ { "LFinger", "lMid1" } });
    QTRY_COMPARE_WITH_TIMEOUT(
        w.clipDocument()->document()->analysis()->roleJoints[finger], std::string("lMid1"), 20000);
    QVERIFY(store.lookup(signature).has_value());

    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_02.bvh"))));
    QCOMPARE(w.clipDocument()->document()->analysis()->roleJoints[finger], std::string("lMid1"));
    QCOMPARE(w.clipDocument()->document()->analysis()->roles.source[finger], RoleSource::User);

    // 05_20 has another skeleton (MotionBuilder names): its own roles.
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/05_20.bvh"))));
    QVERIFY(w.clipDocument()->document()->analysis()->roles.source[finger] != RoleSource::User);
}

// With a folder opener set (app/main_gui.cpp sets the library window's), a dropped folder and
// File ▸ Open Folder open a library; without one the window refuses folders.
void TestClipWindow::droppedFolderOpensALibrary()
{
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QMimeData folder;
    folder.setUrls({ QUrl::fromLocalFile(dir.path()) });
    QDragEnterEvent refused(QPoint(10, 10), Qt::CopyAction, &folder, Qt::LeftButton, {});
    QApplication::sendEvent(&w, &refused);
    QVERIFY(!refused.isAccepted());
    auto* openFolder = w.findChild<QAction*>(QStringLiteral("actionOpenFolder"));
    QVERIFY(openFolder);
    QVERIFY(!openFolder->isVisible());

    QStringList opened;
    w.setFolderOpener([&](const QString& d) { opened << d; });
    QVERIFY(openFolder->isVisible());
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &folder, Qt::LeftButton, {});
    QApplication::sendEvent(&w, &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &folder, Qt::LeftButton, {});
    QApplication::sendEvent(&w, &drop);
    QCOMPARE(opened, QStringList { dir.path() });
}

// The views draw the upright clip (issue 10), made by the session's worker beside the analysis
// and handed to the document with it (not copied on the UI thread). A Z-up file (mocap-wild's
// dab) is drawn standing on +Y — its head above its feet, read off the rest pose — with the
// values of uprightClip() of the file read here; a Y-up clip is drawn as itself, the same object.
void TestClipWindow::drawClipComesWithTheAnalysis()
{
    KEYPOSE_QREQUIRE_MOCAP("../mocap-wild/fair-animdraw__dab.bvh", dab);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("../mocap-wild/fair-animdraw__dab.bvh"))));
    const KeyposeDocument* doc = w.clipDocument()->document();
    QVERIFY(doc->drawClip() && doc->drawClip() != doc->clip());
    const Clip file = loadClip(dab.toStdString());
    const Clip expected = uprightClip(file, doc->analysis()->roles.up);
    QVERIFY(doc->drawClip()->motion.values == expected.motion.values);
    QCOMPARE(doc->drawClip()->skeleton.offsets, expected.skeleton.offsets);
    const RoleMap roles = findRoles(file.skeleton);
    const int head = roles.joints[static_cast<int>(Role::Head)];
    const int foot = roles.joints[static_cast<int>(Role::LAnkle)];
    const Pose drawn = restPose(doc->drawClip()->skeleton);
    const Eigen::Vector3d span = drawn.positions[head] - drawn.positions[foot];
    QVERIFY2(span.y() > 0.8 * span.norm(), "the Z-up clip is not drawn standing on +Y");

    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    QCOMPARE(doc->analysis()->roles.up.axis, 1);
    QVERIFY(doc->sharedDrawClip() == doc->sharedClip());
}

namespace {

ExportSettings exportSettings(const QString& dir)
{
    ExportSettings s;
    s.dir = dir;
    s.size = QSize(200, 160);
    return s;
}

// Waits for the window's background export to end.
bool waitExported(MainWindow& w, int ms = 60000)
{
    return QTest::qWaitFor([&] { return !w.clipDocument()->isExporting(); }, ms);
}

// Exports into `dir` in the background, closing every modal dialog that opens meanwhile (and
// 100 ms after): `modal` says whether one did; `finished`, exportFinished()'s arguments.
bool exportClosingModals(MainWindow& w, const QString& dir, QList<QVariant>* finished, bool* modal)
{
    *modal = false;
    QTimer watcher;
    QObject::connect(&watcher, &QTimer::timeout, [modal] {
        if (QWidget* m = QApplication::activeModalWidget()) {
            *modal = true;
            m->close();
        }
    });
    watcher.start(10);
    QSignalSpy spy(w.clipDocument(), &ClipDocument::exportFinished);
    w.clipShell()->startExport(exportSettings(dir));
    const bool ended = waitExported(w);
    QTest::qWait(100);
    if (!ended || spy.count() != 1)
        return false;
    *finished = spy.first();
    return true;
}

} // namespace

// Export Keyposes runs in the background: the event loop keeps running (a timer ticks), the
// status bar shows its progress and a Cancel, and it writes the same files as the synchronous
// path (same names; the same pixels in every PNG; the same bytes in the lists).
void TestClipWindow::backgroundExportWritesTheSameFiles()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir, here, there;
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    const QStringList expected = w.clipDocument()->exportKeyposes(
        exportSettings(here.path()), w.clipView()->exportCamera());
    QVERIFY(expected.size() >= 4); // pictures, sheet, JSON, CSV

    int ticks = 0;
    QTimer timer;
    connect(&timer, &QTimer::timeout, this, [&] { ++ticks; });
    timer.start(5);
    QSignalSpy finished(w.clipDocument(), &ClipDocument::exportFinished);
    w.clipShell()->startExport(exportSettings(there.path()));
    QVERIFY(w.clipDocument()->isExporting());
    auto* bar = w.findChild<QProgressBar*>(QStringLiteral("exportProgress"));
    auto* cancel = w.findChild<QToolButton*>(QStringLiteral("cancelExport"));
    QVERIFY(bar && cancel);
    QVERIFY(!bar->isHidden() && !cancel->isHidden());
    QCOMPARE(bar->maximum(), int(w.clipDocument()->document()->keyposes().size()));
    QVERIFY(waitExported(w));
    QVERIFY(ticks > 0);
    QVERIFY(bar->isHidden() && cancel->isHidden());
    QCOMPARE(finished.count(), 1);
    QCOMPARE(finished.first().at(1).toString(), QString());
    const QStringList files = finished.first().at(0).toStringList();
    QCOMPARE(files.size(), expected.size());
    for (int i = 0; i < files.size(); ++i) {
        QCOMPARE(QFileInfo(files[i]).fileName(), QFileInfo(expected[i]).fileName());
        if (files[i].endsWith(QStringLiteral(".png"))) {
            const QImage a(files[i]), b(expected[i]);
            QVERIFY(!a.isNull());
            QVERIFY2(a.convertToFormat(QImage::Format_ARGB32)
                    == b.convertToFormat(QImage::Format_ARGB32),
                qPrintable(QFileInfo(files[i]).fileName()));
        } else {
            QFile a(files[i]), b(expected[i]);
            QVERIFY(a.open(QIODevice::ReadOnly) && b.open(QIODevice::ReadOnly));
            QCOMPARE(a.readAll(), b.readAll());
        }
    }
    QVERIFY2(w.statusBar()->currentMessage().contains(QStringLiteral("Exported")),
        qPrintable(w.statusBar()->currentMessage()));
}

// A picture that cannot be written (a folder in its place: fails for root too) ends the export
// with the reason in the status bar and a notice that does not block: no modal dialog, neither
// while the export runs nor when it ends.
void TestClipWindow::failedExportOpensNoDialog()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir, here, there;
    MainWindow w;
    w.setInteractive(true);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    const QStringList expected = w.clipDocument()->exportKeyposes(
        exportSettings(here.path()), w.clipView()->exportCamera());
    const QString blocked = QFileInfo(expected.at(1)).fileName(); // the second picture
    QVERIFY(QDir(there.path()).mkpath(blocked));
    QList<QVariant> finished;
    bool modal = true;
    QVERIFY(exportClosingModals(w, there.path(), &finished, &modal));
    QVERIFY2(!modal, "a modal dialog opened while the export ran or ended");
    QVERIFY2(finished.at(1).toString().contains(blocked),
        qPrintable(finished.at(1).toString()));
    QVERIFY2(w.lastMessage().startsWith(QStringLiteral("Export failed")),
        qPrintable(w.lastMessage()));
    QVERIFY(w.statusBar()->currentMessage().contains(blocked));
    QMessageBox* notice = w.clipShell()->exportNotice();
    QVERIFY(notice && notice->isVisible() && !notice->isModal());
    // The lists are not written after a failed picture (as in the synchronous path).
    QVERIFY(QDir(there.path()).entryList({ QStringLiteral("*.json") }).isEmpty());
}

// The same with a folder the user cannot write (as nobody: root writes anywhere; see
// tests/ui/CMakeLists.txt): the export fails at its first picture and says so, without a dialog.
void TestClipWindow::exportToARealReadOnlyFolder()
{
    if (geteuid() == 0)
        QSKIP("root ignores permissions; keypose_ui_clip_window_unprivileged runs this as nobody");
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir, out;
    MainWindow w;
    w.setInteractive(true);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    QVERIFY(QFile::setPermissions(
        out.path(), QFile::ReadOwner | QFile::ExeOwner | QFile::ReadOther | QFile::ExeOther));
    auto restore = qScopeGuard([&] {
        QFile::setPermissions(out.path(), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
    });
    QList<QVariant> finished;
    bool modal = true;
    QVERIFY(exportClosingModals(w, out.path(), &finished, &modal));
    QVERIFY2(!modal, "a modal dialog opened while the export ran or ended");
    QVERIFY(finished.at(0).toStringList().isEmpty());
    QVERIFY2(w.lastMessage().startsWith(QStringLiteral("Export failed")),
        qPrintable(w.lastMessage()));
    QVERIFY(w.clipShell()->exportNotice() && w.clipShell()->exportNotice()->isVisible());
    QVERIFY(QDir(out.path()).entryList(QDir::Files).isEmpty());
}

// Closing (deleting) the window while it exports: the export stops before its next picture and
// its thread is waited for — no crash, nothing written afterwards, no thread left behind.
void TestClipWindow::closingDuringAnExportStopsIt()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir, out;
    auto* w = new MainWindow;
    w->setInteractive(false);
    QVERIFY(openAndWait(*w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    const int pictures = int(w->clipDocument()->document()->keyposes().size());
    QVERIFY(pictures >= 3);
    ExportSettings big = exportSettings(out.path());
    big.size = QSize(1600, 1600); // slow enough to be caught mid-way
    big.sheet = false;
    w->clipShell()->startExport(big);
    QVERIFY(w->clipDocument()->isExporting());
    QVERIFY(QTest::qWaitFor(
        [&] { return !QDir(out.path()).entryList({ QStringLiteral("*.png") }).isEmpty(); },
        60000));
    w->close();
    delete w;
    const int written = int(QDir(out.path()).entryList({ QStringLiteral("*.png") }).size());
    QTest::qWait(1000);
    QCOMPARE(int(QDir(out.path()).entryList({ QStringLiteral("*.png") }).size()), written);
    QVERIFY2(written < pictures, "the export ran to its end");
}

// The speed plot's legend was inset at the top right of its axis rect, over the right end of V.
// Now it has a row of its own: it meets no part of the rectangle the curves are drawn in, and
// every entry (V, candidates, keyposes, and the F[V,f] overlays) is still in it.
void TestClipWindow::speedLegendHidesNoData()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    w.resize(1600, 1000);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    SpeedPlot* plot = w.clipView()->speedPlot();
    plot->setFilteredScales({ 2.0, 0.5 });
    plot->replot();
    const QRect curves = plot->axisRect()->rect();
    const QRect legend = plot->legend->outerRect();
    QVERIFY(!curves.isEmpty() && !legend.isEmpty());
    QVERIFY2(!curves.intersects(legend),
        qPrintable(QStringLiteral("legend (%1, %2 %3×%4) over the curves (%5, %6 %7×%8)")
                       .arg(legend.x()).arg(legend.y()).arg(legend.width()).arg(legend.height())
                       .arg(curves.x()).arg(curves.y()).arg(curves.width()).arg(curves.height())));
    QVERIFY(plot->rect().contains(legend));
    QCOMPARE(plot->legend->itemCount(), 5);
}

// Issue 14: a script (or a second window) writes the clip's sidecar while the window has it open.
// On activation the window merges it; its next edit stores only its own frame, so the outside
// frame is not erased (on main the whole set was written back).
void TestClipWindow::sidecarChangedOutsideIsMergedNotErased()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, copyMocap(dir, QStringLiteral("bvh/07_01.bvh"))));
    const std::vector<int> k = w.clipDocument()->document()->keyposes();
    QVERIFY(k.size() >= 3);
    QSignalSpy saved(&w, &MainWindow::editsSaved);
    w.clipDocument()->playback()->seekFrame(k[0]);
    w.clipView()->removeKeypose();
    QVERIFY(QTest::qWaitFor([&] { return saved.count() == 1; }, 5000));
    // Outside: another writer removes k[1] in the sidecar.
    const std::string sidecar = w.clipDocument()->annotations()->location(AnnotationKind::Edits).toStdString();
    KeyposeEdits outside = loadEdits(sidecar);
    outside.overrides[k[1]] = false;
    saveEdits(sidecar, "07_01.bvh", outside);
    // The window's next edit, before any merge: the outside frame survives in the file.
    w.clipDocument()->playback()->seekFrame(k[2]);
    w.clipView()->removeKeypose();
    QVERIFY(QTest::qWaitFor([&] { return saved.count() == 2; }, 5000));
    QCOMPARE(loadEdits(sidecar).overrides,
        (std::map<int, bool> { { k[0], false }, { k[1], false }, { k[2], false } }));
    // And the window shows it once merged (activation does the same).
    QVERIFY(w.clipDocument()->document()->isKeypose(k[1]));
    QVERIFY(w.mergeOutsideChanges());
    QVERIFY(!w.clipDocument()->document()->isKeypose(k[1]));
    QCOMPARE(
        w.clipDocument()->document()->undoStack()->count(), 2); // the merge is not an undo step
    QVERIFY(!w.isWindowModified());
}

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("KeyposeTest"));
    QApplication::setApplicationName(QStringLiteral("clip-window"));
    TestClipWindow test;
    return QTest::qExec(&test, argc, argv);
}
#include "test_clip_window.moc"
