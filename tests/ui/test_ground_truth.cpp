// The clip view's ground-truth track, live P/R/F and method switch (issue 8), on real clips
// (bvh/07_01.bvh, bvh/07_02.bvh) copied into temporary folders: T marks and unmarks, a drag
// moves a mark, each one undoable; the truth file written is re-read by the engine's reader;
// a read-only folder falls back to the per-user store without a dialog; the F shown equals
// scoreKeyposes computed here; a library clip's truth goes to library.db and survives
// reopening; the compared method's row holds curveSimplificationKeyposes' frames.
// Needs a GL context: run under Xvfb (label "gl"); realReadOnlyFolder also runs as nobody.
#include "core/evaluation/curve_simplification.h"
#include "core/evaluation/fmeasure.h"
#include "core/evaluation/methods.h"
#include "core/evaluation/truth.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "core/library/library.h"
#include "ui/commands/truth_commands.h"
#include "ui/library/library_window.h"
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_view.h"
#include "ui/session/playback_controller.h"
#include "ui/session/annotation_store.h"
#include "ui/views/method_overlay.h"
#include "ui/views/speed_plot.h"
#include "ui/views/timeline.h"

#include <QAction>
#include <QComboBox>
#include <QDirIterator>
#include <QFile>
#include <QLabel>
#include <QMessageBox>
#include <QScopeGuard>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>
#include <unistd.h>

using namespace keypose;
using namespace keypose::ui;

namespace {

QString copyMocap(const QString& dir, const QString& relative)
{
    const QString target = QDir(dir).filePath(QFileInfo(relative).fileName());
    QFile::remove(target);
    return QFile::copy(QDir(keypose::test::mocapDir()).filePath(relative), target) ? target
                                                                                   : QString();
}

bool openAndWait(MainWindow& w, const QString& path)
{
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(path);
    return QTest::qWaitFor([&] { return !ready.isEmpty() || !failed.isEmpty(); }, 60000)
        && !ready.isEmpty() && !w.clipDocument()->session()->isBusy();
}

// Shows `w` at 1600×1000 without dialogs, active (T and Ctrl+Z go to it).
bool showWindow(MainWindow& w)
{
    w.setInteractive(false);
    w.resize(1600, 1000);
    w.show();
    if (!QTest::qWaitForWindowExposed(&w))
        return false;
    w.activateWindow();
    return QTest::qWaitForWindowActive(&w);
}

// The frames a truth file holds, read by the engine's own reader.
std::vector<int> framesOnDisk(const QString& path)
{
    return loadTruth(path.toStdString()).frames;
}

// The frames the timeline's truth row shows right now.
std::vector<int> marks(const ClipView* view)
{
    const auto& truth = view->clipDocument()->document()->truth();
    return truth ? truth->frames : std::vector<int> {};
}

// Three frames between the clip's first used frame and its end, away from each other.
std::vector<int> threeFrames(const Analysis& a)
{
    const int n = a.frames - a.firstFrame;
    return { a.firstFrame + n / 5, a.firstFrame + n / 2, a.firstFrame + 4 * n / 5 };
}

} // namespace

class TestGroundTruth : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void markMoveUnmarkWithUndoAndTheFileReadsBack();
    void existingTruthShowsOnOpenWithItsCategoryAndLiveF();
    void realReadOnlyFolder();
    void methodRowShowsCurveSimplificationFrames();
    void libraryClipTruthGoesToTheDatabaseAndSurvivesReopening();
    void compareShowsTheComparedMethodsScore();
    void categoryChangesAfterTheFirstMark();

private:
    QString m_source;
};

void TestGroundTruth::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    m_source = source;
    QStandardPaths::setTestModeEnabled(true);
    QSettings().remove("view/compareMethod");
}

void TestGroundTruth::markMoveUnmarkWithUndoAndTheFileReadsBack()
{
    QTemporaryDir dir;
    const QString clip = copyMocap(dir.path(), "bvh/07_01.bvh");
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, clip));
    ClipView* view = w.clipView();
    KeyposeDocument* doc = view->clipDocument()->document();
    QVERIFY(!doc->truth());
    QVERIFY(view->scoreText().contains("no ground truth"));
    const QString file = QString::fromStdString(truthPathFor(clip.toStdString()));
    const std::vector<int> f = threeFrames(*doc->analysis());

    // T is the documented key, and nothing else in the window takes it.
    QCOMPARE(view->clipActions()->markTruth->shortcut(), QKeySequence(Qt::Key_T));
    for (QAction* a : w.findChildren<QAction*>())
        if (a != view->clipActions()->markTruth)
            QVERIFY2(!a->shortcuts().contains(QKeySequence(Qt::Key_T)), qPrintable(a->text()));

    QSignalSpy saved(view->clipDocument()->annotations(), &AnnotationStore::saved);
    for (int frame : f) {
        view->clipDocument()->playback()->seekFrame(frame);
        QTest::keyClick(&w, Qt::Key_T);
    }
    QCOMPARE(marks(view), f);
    QCOMPARE(doc->undoStack()->count(), 3);
    QVERIFY(QTest::qWaitFor([&] { return QFileInfo::exists(file); }, 5000));
    QVERIFY(QTest::qWaitFor([&] { return framesOnDisk(file) == f; }, 5000));
    const GroundTruth written = loadTruth(file.toStdString());
    QCOMPARE(QString::fromStdString(written.category), QStringLiteral("unknown"));
    QCOMPARE(QString::fromStdString(written.clip), QStringLiteral("07_01.bvh"));
    QVERIFY(!written.madeBy.empty());
    QVERIFY(!written.span); // a new truth: the default span

    // Drag the middle mark 7 frames later on the timeline's truth row.
    Timeline* timeline = view->timeline();
    const int to = f[1] + 7;
    const QPoint press(int(std::lround(timeline->xOfFrame(f[1]))), timeline->truthRowY());
    // The drop point: the x whose nearest frame is `to` (frameAt rounds).
    const QPoint drop(int(std::lround(timeline->xOfFrame(to))), timeline->truthRowY());
    QTest::mousePress(timeline, Qt::LeftButton, {}, press);
    QMouseEvent move(QEvent::MouseMove, drop, timeline->mapToGlobal(drop), Qt::NoButton,
        Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(timeline, &move);
    QTest::mouseRelease(timeline, Qt::LeftButton, {}, drop);
    const std::vector<int> moved = { f[0], to, f[2] };
    QCOMPARE(marks(view), moved);
    QCOMPARE(doc->undoStack()->count(), 4);
    QVERIFY(QTest::qWaitFor([&] { return framesOnDisk(file) == moved; }, 5000));

    // Unmark the first with T at its frame.
    view->clipDocument()->playback()->seekFrame(f[0]);
    QTest::keyClick(&w, Qt::Key_T);
    QCOMPARE(marks(view), (std::vector<int> { to, f[2] }));

    // Undo, step by step, back to no truth at all; redo, step by step, to the same state.
    std::vector<std::vector<int>> states = { {}, { f[0] }, { f[0], f[1] }, f, moved,
        { to, f[2] } };
    for (int i = int(states.size()) - 2; i >= 0; --i) {
        QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
        QCOMPARE(marks(view), states[size_t(i)]);
    }
    QVERIFY(!doc->truth()); // the first mark made it: its undo removes it
    QVERIFY(QTest::qWaitFor([&] { return !QFileInfo::exists(file); }, 5000));
    for (size_t i = 1; i < states.size(); ++i) {
        QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QCOMPARE(marks(view), states[i]);
    }
    QVERIFY(QTest::qWaitFor([&] { return QFileInfo::exists(file); }, 5000));
    QVERIFY(QTest::qWaitFor([&] { return framesOnDisk(file) == states.back(); }, 5000));
    QVERIFY(!view->clipDocument()->annotations()->hasUnsaved(AnnotationKind::Truth));
    QVERIFY(!saved.isEmpty());

    // Reopening the clip shows what was stored.
    QVERIFY(openAndWait(w, clip));
    QCOMPARE(marks(view), states.back());
    QVERIFY(doc->undoStack()->count() == 0);
}

void TestGroundTruth::existingTruthShowsOnOpenWithItsCategoryAndLiveF()
{
    // The shipped truth of 07_01 (script/derive-truth) beside a copy of the clip.
    QTemporaryDir dir;
    const QString clip = copyMocap(dir.path(), "bvh/07_01.bvh");
    const QString shipped = QStringLiteral(KEYPOSE_TEST_DATA_DIR "/truth/07_01.bvh.truth.json");
    const GroundTruth truth = loadTruth(shipped.toStdString());
    QVERIFY(QFile::copy(shipped, QString::fromStdString(truthPathFor(clip.toStdString()))));

    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, clip));
    ClipView* view = w.clipView();
    KeyposeDocument* doc = view->clipDocument()->document();
    QVERIFY(doc->truth());
    QCOMPARE(doc->truth()->frames, truth.frames);
    auto* category = view->findChild<QComboBox*>("truthCategory");
    QVERIFY(category);
    QCOMPARE(category->currentText(), QStringLiteral("walk"));
    auto* label = view->findChild<QLabel*>("truthScore");
    QVERIFY(label);

    // The figures shown are scoreKeyposes on the keyposes after edits, with the truth's span.
    const auto figures = [](const Score& s) {
        return QStringLiteral("P %1  R %2  F %3")
            .arg(s.precision, 0, 'f', 2)
            .arg(s.recall, 0, 'f', 2)
            .arg(s.f, 0, 'f', 2);
    };
#define EXPECT_SHOWN(keyposes)                                                                     \
    do {                                                                                           \
        const Score s_ = scoreKeyposes(keyposes, truth.frames, truth.scoreOptions());              \
        QVERIFY2(label->text().contains(figures(s_)),                                              \
            qPrintable(label->text() + " vs " + figures(s_)));                                     \
        QVERIFY(view->clipDocument()->truthScore());                                               \
        QCOMPARE(view->clipDocument()->truthScore()->f, s_.f);                                     \
        QVERIFY(label->text().startsWith(QStringLiteral("%1 kp").arg((keyposes).size())));         \
    } while (false)
    const std::vector<int> automatic = doc->analysis()->keyposes;
    EXPECT_SHOWN(automatic);
    const Score full = scoreKeyposes(automatic, truth.frames, truth.scoreOptions());

    // Toggle a keypose off: the figures change at once (no event loop in between).
    std::vector<int> after = automatic;
    const int removed = after[after.size() / 2];
    after.erase(after.begin() + std::ptrdiff_t(after.size() / 2));
    view->clipDocument()->playback()->seekFrame(removed);
    view->removeKeypose();
    QCOMPARE(doc->keyposes(), after);
    EXPECT_SHOWN(after);
    // So that the test can fail: removing a keypose that matched a truth frame lowers F.
    bool matched = false;
    for (const auto& [d, t] : full.pairs)
        matched = matched || d == removed;
    if (matched)
        QVERIFY(view->clipDocument()->truthScore()->f < full.f);
    // Add a keypose at a truth frame that is none: the figures follow again.
    view->clipDocument()->playback()->seekFrame(truth.frames.front());
    if (!doc->isKeypose(truth.frames.front())) {
        view->addKeyposeAtCurrentFrame();
        EXPECT_SHOWN(doc->keyposes());
    }
#undef EXPECT_SHOWN
    // A new mark keeps the existing truth's category and span.
    view->clipDocument()->playback()->seekFrame(truth.frames.back() - 5);
    view->toggleTruthAtCurrentFrame();
    QCOMPARE(QString::fromStdString(doc->truth()->category), QStringLiteral("walk"));
    QVERIFY(doc->truth()->span);
    QCOMPARE(doc->truth()->span->first, truth.span->first);
    const GroundTruth marked = *doc->truth();
    const Score s = scoreKeyposes(doc->keyposes(), marked.frames, marked.scoreOptions());
    QCOMPARE(view->clipDocument()->truthScore()->f, s.f);
    QCOMPARE(view->clipDocument()->truthScore()->truth, int(truth.frames.size()) + 1);

    const QString shot = QDir(QStandardPaths::writableLocation(QStandardPaths::TempLocation))
                             .filePath("keypose-ground-truth.png");
    view->setCompareMethod("curve-simplification");
    QVERIFY(QTest::qWaitFor(
        [&] { return !view->clipDocument()->methodOverlay()->frames().empty(); }, 20000));
    QTest::qWait(300);
    w.snapshot().save(shot);
    qInfo("screenshot: %s", qPrintable(shot));
    view->setCompareMethod({});
}

void TestGroundTruth::realReadOnlyFolder()
{
    if (geteuid() == 0)
        QSKIP("root ignores permissions; keypose_ui_ground_truth_unprivileged runs this as nobody");
    QTemporaryDir dir, perUser;
    const QString clip = copyMocap(dir.path(), "bvh/07_01.bvh");
    QVERIFY(!clip.isEmpty());
    QVERIFY(QFile::setPermissions(
        dir.path(), QFile::ReadOwner | QFile::ExeOwner | QFile::ReadOther | QFile::ExeOther));
    auto restore = qScopeGuard([&] {
        QFile::setPermissions(dir.path(), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
    });
    const std::shared_ptr<const Clip> loaded
        = std::make_shared<Clip>(loadClip(clip.toStdString()));
    const std::shared_ptr<const Analysis> analysis = std::make_shared<Analysis>(analyze(*loaded));

    KeyposeDocument doc;
    AnnotationStore store(&doc);
    store.setHome(makeFolderHome(perUser.filePath("truth")));
    const ClipRef ref { clip.toStdString() };
    store.open(ref, nullptr);
    QVERIFY(!store.storedTruth());
    doc.reset(loaded, analysis, {});
    QVERIFY(store.isFallback(AnnotationKind::Truth));
    QSignalSpy saved(&store, &AnnotationStore::saved);
    QSignalSpy failed(&store, &AnnotationStore::saveFailed);
    GroundTruth fresh;
    fresh.clip = "07_01.bvh";
    fresh.category = "walk";
    fresh.madeBy = "nobody";
    const std::vector<int> f = threeFrames(*analysis);
    for (int frame : f)
        doc.undoStack()->push(new SetTruthFrameCommand(&doc, frame, true, fresh));
    QVERIFY(QTest::qWaitFor(
        [&] { return !saved.isEmpty() && !store.hasUnsaved(AnnotationKind::Truth); }, 5000));
    QVERIFY(failed.isEmpty());
    const QString besideFile = QString::fromStdString(truthPathFor(clip.toStdString()));
    QVERIFY(!QFileInfo::exists(besideFile));
    const QString location = store.location(AnnotationKind::Truth);
    QVERIFY(location.startsWith(perUser.filePath("truth")));
    QCOMPARE(framesOnDisk(location), f);
    // A second store (the next session) reads it back from the per-user file.
    KeyposeDocument doc2;
    AnnotationStore again(&doc2);
    again.setHome(makeFolderHome(perUser.filePath("truth")));
    again.open(ref, nullptr);
    const std::optional<GroundTruth> back = again.storedTruth();
    QVERIFY(back);
    QCOMPARE(back->frames, f);
}

void TestGroundTruth::methodRowShowsCurveSimplificationFrames()
{
    QTemporaryDir dir;
    const QString clip = copyMocap(dir.path(), "bvh/07_02.bvh");
    // The independent path: the method's own function on the clip and its analysis.
    const Clip loaded = loadClip(clip.toStdString());
    const Analysis analysis = analyze(loaded);
    // The method's defaults, as the view runs it.
    const std::vector<int> expected = curveSimplificationKeyposes(loaded, analysis);
    QVERIFY(!expected.empty());

    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, clip));
    ClipView* view = w.clipView();
    auto* combo = view->findChild<QComboBox*>("compareMethod");
    QVERIFY(combo);
    QCOMPARE(combo->itemText(0), QStringLiteral("none"));
    QVERIFY(combo->findText("adaptive") < 0);
    QVERIFY(combo->findText("curve-simplification") > 0);
    QSignalSpy changed(view->clipDocument()->methodOverlay(), &MethodOverlay::framesChanged);
    combo->setCurrentIndex(combo->findText("curve-simplification"));
    // Off the UI thread: the call returns before the result, which lands later.
    QVERIFY(view->clipDocument()->methodOverlay()->isRunning() || !changed.isEmpty());
    QVERIFY(QTest::qWaitFor(
        [&] { return !view->clipDocument()->methodOverlay()->isRunning(); }, 30000));
    QCOMPARE(view->clipDocument()->methodOverlay()->frames(), expected);
    QCOMPARE(view->speedPlot()->methodFramesShown(), expected);

    // Another clip: recomputed for it; "none" clears the rows.
    const QString other = copyMocap(dir.path(), "bvh/07_01.bvh");
    QVERIFY(openAndWait(w, other));
    QVERIFY(QTest::qWaitFor(
        [&] { return !view->clipDocument()->methodOverlay()->isRunning(); }, 30000));
    const Clip otherClip = loadClip(other.toStdString());
    QCOMPARE(view->clipDocument()->methodOverlay()->frames(),
        curveSimplificationKeyposes(otherClip, analyze(otherClip)));
    combo->setCurrentIndex(0);
    QVERIFY(view->clipDocument()->methodOverlay()->frames().empty());
    QVERIFY(view->speedPlot()->methodFramesShown().empty());
}

void TestGroundTruth::libraryClipTruthGoesToTheDatabaseAndSurvivesReopening()
{
    QTemporaryDir dir;
    const QString root = dir.filePath("lib");
    QVERIFY(QDir().mkpath(root));
    QVERIFY(!copyMocap(root, "bvh/07_01.bvh").isEmpty());
    QVERIFY(!copyMocap(root, "bvh/07_02.bvh").isEmpty());
    std::vector<int> f;
    qint64 id = -1;
    {
        LibraryWindow w;
        w.setInteractive(false);
        w.resize(1600, 1000);
        w.show();
        QSignalSpy opened(&w, &LibraryWindow::libraryOpened);
        QSignalSpy indexed(&w, &LibraryWindow::indexingFinished);
        w.openLibrary(root);
        QVERIFY(QTest::qWaitFor([&] { return !opened.isEmpty(); }, 30000));
        QVERIFY(QTest::qWaitFor([&] { return !indexed.isEmpty(); }, 120000));
        const auto lib = library::Library::open(root.toStdString());
        id = lib->files().clipByPath("07_01.bvh")->id;
        QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
        w.openClip(id);
        QVERIFY(QTest::qWaitFor([&] { return !clipOpened.isEmpty(); }, 60000));
        ClipView* view = w.clipView();
        QSignalSpy saved(view->clipDocument()->annotations(), &AnnotationStore::saved);
        f = threeFrames(*view->clipDocument()->document()->analysis());
        for (int frame : f) {
            view->clipDocument()->playback()->seekFrame(frame);
            view->toggleTruthAtCurrentFrame();
        }
        AnnotationStore* store = view->clipDocument()->annotations();
        QVERIFY(QTest::qWaitFor([&] { return !store->hasUnsaved(AnnotationKind::Truth); }, 5000));
        QVERIFY(store->location(AnnotationKind::Truth).contains("library.db"));
        // In library.db (read by a second connection), not beside the clip.
        const std::optional<GroundTruth> stored = lib->truth(id);
        QVERIFY(stored);
        QCOMPARE(stored->frames, f);
        QVERIFY(!QFileInfo::exists(QDir(root).filePath("07_01.bvh.truth.json")));
    }
    LibraryWindow w;
    w.setInteractive(false);
    w.show();
    QSignalSpy opened(&w, &LibraryWindow::libraryOpened);
    w.openLibrary(root);
    QVERIFY(QTest::qWaitFor([&] { return !opened.isEmpty(); }, 30000));
    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    w.openClip(id);
    QVERIFY(QTest::qWaitFor([&] { return !clipOpened.isEmpty(); }, 60000));
    QVERIFY(w.clipDocument()->document()->truth());
    QCOMPARE(w.clipDocument()->document()->truth()->frames, f);
}

// Issue 15: "Compare with" showed P/R/F only for the adaptive method. With marks and a compared
// method, the score line carries that method's P/R/F too, computed here with the method's own
// function and the engine's scorer.
void TestGroundTruth::compareShowsTheComparedMethodsScore()
{
    QTemporaryDir dir;
    const QString clip = copyMocap(dir.path(), "bvh/07_02.bvh");
    const Clip loaded = loadClip(clip.toStdString());
    const Analysis analysis = analyze(loaded);
    const std::vector<int> other = curveSimplificationKeyposes(loaded, analysis);
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, clip));
    ClipView* view = w.clipView();
    for (int frame : threeFrames(analysis)) {
        view->clipDocument()->playback()->seekFrame(frame);
        QTest::keyClick(&w, Qt::Key_T);
    }
    QCOMPARE(marks(view), threeFrames(analysis));
    auto* combo = view->findChild<QComboBox*>("compareMethod");
    QVERIFY(combo);
    combo->setCurrentIndex(combo->findText("curve-simplification"));
    QVERIFY(QTest::qWaitFor(
        [&] { return !view->clipDocument()->methodOverlay()->isRunning(); }, 30000));
    QCOMPARE(view->clipDocument()->methodOverlay()->frames(), other);
    const GroundTruth& truth = *view->clipDocument()->document()->truth();
    const Score s = scoreKeyposes(other, truth.frames, truth.scoreOptions());
    const QString expected = QStringLiteral("curve-simplification: P %1  R %2  F %3")
                                 .arg(s.precision, 0, 'f', 2)
                                 .arg(s.recall, 0, 'f', 2)
                                 .arg(s.f, 0, 'f', 2);
    QVERIFY2(view->scoreText().contains(expected),
             qPrintable(view->scoreText() + QStringLiteral(" lacks ") + expected));
    auto* label = view->findChild<QLabel*>("truthScore");
    QVERIFY(label && label->text().contains(expected));
    // "none": the line has the adaptive score alone again.
    combo->setCurrentIndex(0);
    QVERIFY(!view->scoreText().contains(QStringLiteral("curve-simplification")));
    QSettings().remove("view/compareMethod");
}

// Issue 15: the ground-truth category locked after the first mark. Changed once the truth has
// marks, it is one undoable edit that reaches the file; undo puts the old category back too.
void TestGroundTruth::categoryChangesAfterTheFirstMark()
{
    QTemporaryDir dir;
    const QString clip = copyMocap(dir.path(), "bvh/07_01.bvh");
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, clip));
    ClipView* view = w.clipView();
    const QString file = QString::fromStdString(truthPathFor(clip.toStdString()));
    const std::vector<int> f = threeFrames(*view->clipDocument()->document()->analysis());
    for (int frame : {f[0], f[2]}) { // two: one mark alone is not stored (it cannot be scored)
        view->clipDocument()->playback()->seekFrame(frame);
        QTest::keyClick(&w, Qt::Key_T);
    }
    const std::vector<int> marked {f[0], f[2]};
    QCOMPARE(marks(view), marked);
    QVERIFY2(QTest::qWaitFor([&] { return QFileInfo::exists(file); }, 5000), qPrintable(file));
    auto* combo = view->findChild<QComboBox*>("truthCategory");
    QVERIFY(combo);
    QVERIFY(combo->isEnabled());
    const QString before = combo->currentText();
    const int walk = combo->findText(QStringLiteral("walk"));
    QVERIFY(walk >= 0 && combo->itemText(walk) != before);
    // As the person chooses it: the popup's item, which emits activated().
    combo->setCurrentIndex(walk);
    emit combo->activated(walk);
    QCOMPARE(QString::fromStdString(view->clipDocument()->document()->truth()->category),
        QStringLiteral("walk"));
    QVERIFY(QTest::qWaitFor(
        [&] { return loadTruth(file.toStdString()).category == "walk"; }, 5000));
    QCOMPARE(loadTruth(file.toStdString()).frames, marked);
    view->clipDocument()->document()->undoStack()->undo();
    QCOMPARE(combo->currentText(), before);
    QVERIFY(QTest::qWaitFor(
        [&] { return loadTruth(file.toStdString()).category == before.toStdString(); }, 5000));
}

QTEST_MAIN(TestGroundTruth)
#include "test_ground_truth.moc"
