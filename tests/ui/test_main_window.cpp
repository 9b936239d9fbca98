// The whole window on a real clip (bvh/07_01.bvh, copied into a temporary folder): edits through
// the ranking view (key, checkbox) and the "add at current frame" action, undo, the sidecar file
// written and re-applied on reopen, a failed save, a broken file, playback and the PNG export.
// Needs a GL context: run under Xvfb (label "gl").
#include "core/keypose/edits.h"
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/models/ranking_model.h"
#include "ui/views/ranking_view.h"
#include "ui/views/skeleton_view.h"
#include "tests/qt_test_support.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QAction>
#include <QApplication>
#include <QFile>
#include <QImage>
#include <QScreen>
#include <QSignalSpy>
#include <QWindow>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>

using namespace keypose;
using namespace keypose::ui;

class TestMainWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void editsUndoSidecarAndReopen();
    void failedSaveKeepsEditsAndSaysSo();
    void brokenFileShowsParserMessageAndKeepsClip();
    void playbackFollowsWallClock();
    void exportsThumbnailsAndLists();
    void viewTakesClicksAndKeepsShortcuts();

private:
    // Opens `path` in `w` and waits for the analysis to land.
    static bool openAndWait(MainWindow& w, const QString& path);
    QString copyClip(const QTemporaryDir& dir);
    QTemporaryDir m_dir;
};

bool TestMainWindow::openAndWait(MainWindow& w, const QString& path)
{
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(path);
    return QTest::qWaitFor([&] { return !ready.isEmpty() || !failed.isEmpty(); }, 60000) &&
           !ready.isEmpty();
}

QString TestMainWindow::copyClip(const QTemporaryDir& dir)
{
    const QString source =
        QDir(keypose::test::mocapDir()).filePath(QStringLiteral("bvh/07_01.bvh"));
    const QString target = dir.filePath(QStringLiteral("07_01.bvh"));
    QFile::remove(target);
    return QFile::copy(source, target) ? target : QString();
}

void TestMainWindow::initTestCase()
{
    QStandardPaths::setTestModeEnabled(true);  // QSettings go to a test location
    QVERIFY(m_dir.isValid());
}

void TestMainWindow::editsUndoSidecarAndReopen()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString clip = copyClip(dir);
    QVERIFY(!clip.isEmpty());

    std::vector<int> automatic;
    KeyposeEdits edited;
    {
        MainWindow w;
        w.setInteractive(false);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        w.activateWindow();
        QVERIFY(openAndWait(w, clip));
        QVERIFY(!w.windowTitle().isEmpty());
        KeyposeDocument* doc = w.clipDocument()->document();
        automatic = doc->automaticKeyposes();
        QVERIFY(automatic.size() >= 2);
        QCOMPARE(doc->keyposes(), automatic);
        QVERIFY(!w.isWindowModified());
        RankingView* view = w.clipView()->rankingView();
        RankingModel* model = w.clipView()->rankingModel();
        QCOMPARE(model->rowCount(), int(doc->analysis()->candidates.size()));

        // 1. Remove the strongest keypose with K on its selected row.
        view->setFocus();
        view->selectRow(0);
        const int first = model->frameAt(0);
        QCOMPARE(w.clipDocument()->playback()->frame(), first); // selecting a row seeks
        QVERIFY(doc->isKeypose(first));
        QTest::keyClick(view, Qt::Key_K);
        QVERIFY(!doc->isKeypose(first));
        QCOMPARE(doc->keyposes().size(), automatic.size() - 1);

        // 2. Re-add it with the row's checkbox (a mouse click on the indicator).
        const QRect cell = view->visualRect(model->index(0, RankingModel::KeyposeColumn));
        QTest::mouseClick(view->viewport(), Qt::LeftButton, {},
                          QPoint(cell.left() + 11, cell.center().y()));
        QVERIFY2(doc->isKeypose(first), "the checkbox click did not re-add the keypose");

        // 3. Remove the second-ranked keypose with Delete.
        view->selectRow(1);
        const int second = model->frameAt(1);
        QVERIFY(doc->isKeypose(second));
        QTest::keyClick(view, Qt::Key_Delete);
        QVERIFY(!doc->isKeypose(second));

        // 4. Add a keypose at the current frame (not a candidate) with the action's key.
        int manual = 0;
        for (int f = doc->analysis()->firstFrame + 5;; ++f)
            if (doc->candidateAt(f) < 0 && !doc->isKeypose(f)) {
                manual = f;
                break;
            }
        w.clipDocument()->playback()->seekFrame(manual);
        QCOMPARE(w.clipDocument()->playback()->frame(), manual);
        const int rows = model->rowCount();
        QTest::keyClick(&w, Qt::Key_A);
        QVERIFY(doc->isKeypose(manual));
        QCOMPARE(model->rowCount(), rows + 1);
        const int manualRow = model->rowOfFrame(manual);
        QVERIFY(model->index(manualRow, 0).data(RankingModel::ManualRole).toBool());
        QCOMPARE(view->selectedRow(), manualRow);

        // 5. Undo the addition (Ctrl+Z), the Edit menu's text names the edit before.
        QAction* undo = w.findChild<QAction*>(QStringLiteral("actionUndo"));
        QVERIFY(undo);
        QVERIFY(undo->text().contains(QString::number(manual)));
        QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
        QVERIFY(!doc->isKeypose(manual));
        QCOMPARE(model->rowCount(), rows);
        // ... and redo it (Ctrl+Shift+Z), then undo again: the state kept is "second removed".
        QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QVERIFY(doc->isKeypose(manual));
        undo->trigger();
        QVERIFY(!doc->isKeypose(manual));

        // Every edit is stored (from a queued slot after push()): the sidecar holds exactly the
        // document's edits.
        QTRY_VERIFY_WITH_TIMEOUT(!w.clipShell()->hasUnsavedEdits(), 5000);
        const QString sidecar = w.clipDocument()->annotations()->location(AnnotationKind::Edits);
        QCOMPARE(sidecar, QString::fromStdString(sidecarPath(clip.toStdString())));
        QVERIFY(QFileInfo::exists(sidecar));
        edited = loadEdits(sidecar.toStdString());
        QCOMPARE(edited, doc->edits());
        QCOMPARE(edited.overrides, (std::map<int, bool>{{second, false}}));
        QVERIFY(!w.isWindowModified());
    }

    // Reopen in a new window: the edits come back from the sidecar.
    MainWindow again;
    again.setInteractive(false);
    QVERIFY(openAndWait(again, clip));
    QCOMPARE(again.clipDocument()->document()->edits(), edited);
    std::vector<int> expected = automatic;
    expected.erase(std::find(expected.begin(), expected.end(), edited.overrides.begin()->first));
    QCOMPARE(again.clipDocument()->document()->keyposes(), expected);
    QCOMPARE(again.clipDocument()->document()->undoStack()->count(), 0);
    // Reset to the automatic result is one undoable step, and is stored too.
    again.clipDocument()->resetEdits();
    QCOMPARE(again.clipDocument()->document()->keyposes(), automatic);
    QTRY_VERIFY_WITH_TIMEOUT(!again.clipShell()->hasUnsavedEdits(), 5000);
    QVERIFY(loadEdits(again.clipDocument()->annotations()->location(AnnotationKind::Edits).toStdString()).empty());
}

void TestMainWindow::failedSaveKeepsEditsAndSaysSo()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString clip = copyClip(dir);
    // A folder where the sidecar should go makes every write fail (even for root, for whom a
    // read-only folder is writable).
    QVERIFY(QDir().mkpath(QString::fromStdString(sidecarPath(clip.toStdString()))));
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, clip));
    const int frame = w.clipDocument()->document()->automaticKeyposes().front();
    w.clipDocument()->playback()->seekFrame(frame);
    w.clipView()->removeKeypose();
    QVERIFY(!w.clipDocument()->document()->isKeypose(frame)); // the edit is kept in memory
    QVERIFY(w.clipShell()->hasUnsavedEdits());
    QVERIFY(w.isWindowModified());             // "*" in the title
    QTRY_VERIFY_WITH_TIMEOUT(!w.lastMessage().isEmpty(), 5000);  // the queued save failed
    QVERIFY2(!w.lastMessage().isEmpty() && w.lastMessage().contains(QStringLiteral("not")),
             qPrintable(w.lastMessage()));
}

void TestMainWindow::brokenFileShowsParserMessageAndKeepsClip()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString clip = copyClip(dir);
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, clip));
    const std::string name = w.clipDocument()->document()->clip()->name();

    // A copy cut inside the hierarchy is derived at test time (never stored in the repo).
    QFile in(source);
    QVERIFY(in.open(QIODevice::ReadOnly));
    const QByteArray text = in.readAll();
    const QString broken = dir.filePath(QStringLiteral("broken.bvh"));
    QFile out(broken);
    QVERIFY(out.open(QIODevice::WriteOnly));
    out.write(text.left(text.indexOf("MOTION") / 2));
    out.close();

    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(broken);
    QVERIFY(QTest::qWaitFor([&] { return !failed.isEmpty(); }, 30000));
    const QString message = failed.first().first().toString();
    QVERIFY2(message.contains(QStringLiteral("broken.bvh")) &&
                 message.contains(QStringLiteral("error")),
             qPrintable(message));
    QCOMPARE(w.lastMessage(), message);
    QVERIFY(w.clipDocument()->document()->clip());
    QCOMPARE(
        w.clipDocument()->document()->clip()->name(), name); // the app carries on with what it had
}

void TestMainWindow::playbackFollowsWallClock()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(openAndWait(w, copyClip(dir)));
    w.clipDocument()->playback()->seekFrame(0);
    w.clipDocument()->playback()->setRate(1.0);
    QElapsedTimer clock;
    clock.start();
    w.clipDocument()->playback()->setPlaying(true);
    QTest::qWait(800);
    const double expected
        = clock.elapsed() / 1000.0 * w.clipDocument()->document()->clip()->motion.fps();
    w.clipDocument()->playback()->setPlaying(false);
    // The position follows elapsed time: never ahead of the wall clock; behind it only by what a
    // starved event loop (a loaded machine) delays the last tick.
    QVERIFY2(w.clipDocument()->playback()->frame() <= expected + 3
            && w.clipDocument()->playback()->frame() >= 0.5 * expected,
        qPrintable(QStringLiteral("frame %1, expected about %2")
                       .arg(w.clipDocument()->playback()->frame())
                       .arg(expected)));
    // Half speed covers half the frames (counting timer ticks would cover ~100 at any speed).
    w.clipDocument()->playback()->seekFrame(0);
    w.clipDocument()->playback()->setRate(0.5);
    clock.restart();
    w.clipDocument()->playback()->setPlaying(true);
    QTest::qWait(800);
    const double half
        = clock.elapsed() / 1000.0 * w.clipDocument()->document()->clip()->motion.fps() * 0.5;
    w.clipDocument()->playback()->setPlaying(false);
    QVERIFY2(w.clipDocument()->playback()->frame() <= half + 3
            && w.clipDocument()->playback()->frame() >= 0.5 * half,
        qPrintable(QStringLiteral("frame %1, expected about %2")
                       .arg(w.clipDocument()->playback()->frame())
                       .arg(half)));
}

void TestMainWindow::exportsThumbnailsAndLists()
{
#ifndef KEYPOSE_HAVE_RENDER
    QSKIP("keypose_render not built");
#else
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    QVERIFY(openAndWait(w, copyClip(dir)));
    const std::vector<int> keys = w.clipDocument()->document()->keyposes();
    QVERIFY(keys.size() >= 2);
    ExportSettings settings;
    settings.dir = dir.filePath(QStringLiteral("export"));
    settings.size = QSize(200, 160);
    settings.sheet = true;
    const QStringList files
        = w.clipDocument()->exportKeyposes(settings, w.clipView()->exportCamera());
    QStringList pngs;
    for (const QString& f : files) {
        QVERIFY2(QFileInfo::exists(f), qPrintable(f));
        if (f.endsWith(QStringLiteral(".png")) && !f.endsWith(QStringLiteral("sheet.png")))
            pngs << f;
    }
    QCOMPARE(pngs.size(), int(keys.size()));
    QVERIFY(QFileInfo::exists(QDir(settings.dir).filePath(QStringLiteral("sheet.png"))));
    std::vector<QImage> images;
    for (const QString& f : pngs) {
        QImage image(f);
        QCOMPARE(image.size(), QSize(200, 160));
        // Not blank: a good share of pixels differ from the corner (background) colour.
        const QRgb bg = image.pixel(0, 0);
        int differing = 0;
        for (int y = 0; y < image.height(); y += 2)
            for (int x = 0; x < image.width(); x += 2)
                differing += image.pixel(x, y) != bg;
        QVERIFY2(differing > 200, qPrintable(QStringLiteral("%1: %2 non-background samples")
                                                 .arg(f)
                                                 .arg(differing)));
        images.push_back(image);
    }
    for (size_t i = 1; i < images.size(); ++i)
        QVERIFY2(images[i] != images[i - 1], "two keypose thumbnails are identical");

    // Same camera as the 3-D view: other pictures of the same poses, none blank.
    ExportSettings same = settings;
    same.dir = dir.filePath(QStringLiteral("export-view"));
    same.sideView = false;
    same.sheet = false;
    same.json = same.csv = false;
    const QStringList viewFiles
        = w.clipDocument()->exportKeyposes(same, w.clipView()->exportCamera());
    QCOMPARE(viewFiles.size(), int(keys.size()));
    for (int i = 0; i < viewFiles.size(); ++i) {
        const QImage image(viewFiles[i]);
        QCOMPARE(image.size(), QSize(200, 160));
        QCOMPARE(QFileInfo(viewFiles[i]).fileName(), QFileInfo(pngs[i]).fileName());
        QVERIFY2(image != images[size_t(i)], "the view camera gave the side view's picture");
        const QRgb bg = image.pixel(0, 0);
        int differing = 0;
        for (int y = 0; y < image.height(); y += 2)
            for (int x = 0; x < image.width(); x += 2)
                differing += image.pixel(x, y) != bg;
        QVERIFY2(differing > 200, qPrintable(viewFiles[i]));
    }

    // The lists: one CSV line per keypose plus the header, JSON with as many entries.
    const QString base = dir.filePath(QStringLiteral("export/07_01_keyposes"));
    QFile csv(base + QStringLiteral(".csv"));
    QVERIFY(csv.open(QIODevice::ReadOnly));
    const QList<QByteArray> lines = csv.readAll().trimmed().split('\n');
    QCOMPARE(lines.size(), int(keys.size()) + 1);
    QCOMPARE(lines[1].split(',').first().toInt(), keys.front());
    QFile json(base + QStringLiteral(".json"));
    QVERIFY(json.open(QIODevice::ReadOnly));
    QCOMPARE(QJsonDocument::fromJson(json.readAll()).object()["keyposes"].toArray().size(),
             int(keys.size()));
#endif
}


// The 3-D view is a native child window (ui/views/skeleton_view.h): a click in it gives the
// keyboard focus to the view, the window's shortcuts still work, and snapshot() (docs,
// --screenshot) shows what the screen shows, the view included.
void TestMainWindow::viewTakesClicksAndKeepsShortcuts()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    MainWindow w;
    w.setInteractive(false);
    // On the screen as a whole (QT_SCALE_FACTOR=2 halves the screen): the off-screen part of a
    // window reads back black.
    w.resize(QSize(1200, 800).boundedTo(w.screen()->availableGeometry().size() * 0.95));
    QSignalSpy drawn(&w, &MainWindow::firstFrameDrawn);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.activateWindow();
    QVERIFY(openAndWait(w, copyClip(dir)));
    QTRY_VERIFY_WITH_TIMEOUT(!drawn.isEmpty(), 10000);
    auto* view = qobject_cast<SkeletonView*>(w.clipView()->skeletonWidget());
    QVERIFY(view);
    if (QWindow* native = view->nativeWindow()) {
        QTest::mouseClick(native, Qt::LeftButton, Qt::NoModifier, QPoint(40, 40));
        QTRY_VERIFY(view->hasFocus());
    }
    w.clipDocument()->playback()->seekFrame(0);
    QVERIFY(!w.clipDocument()->playback()->isPlaying());
    QTest::keyClick(w.windowHandle(), Qt::Key_Right); // through the focus widget and shortcuts
    QCOMPARE(w.clipDocument()->playback()->frame(), 1);
    QSignalSpy viewDrawn(view, &SkeletonView::frameDrawn);
    const int stillBefore = view->probe().counts().still;
    QTest::keyClick(w.windowHandle(), Qt::Key_End);
    QCOMPARE(w.clipDocument()->playback()->frame(),
        w.clipDocument()->document()->clip()->motion.frameCount() - 1);
    // The fast frame, then the antialiased still frame once the view rests (what
    // snapshot() draws); slow under the sanitizers and on a loaded machine, where a quiet
    // 300 ms alone did not prove that the still frame had come (CI saw the fast one).
    QTRY_VERIFY_WITH_TIMEOUT(viewDrawn.count() >= 2, 20000);
    QTRY_VERIFY_WITH_TIMEOUT(view->probe().counts().still > stillBefore, 20000);
    // At rest means: no frame for a while and the last one was the still picture (a late fast
    // frame, e.g. a deferred ghost-layer change, is followed by another still one).
    for (int round = 0; round < 10; ++round) {
        keypose::test::waitUntilViewRests(viewDrawn);
        if (view->probe().lastWasStill())
            break;
    }
    QVERIFY(view->probe().lastWasStill());
    const QImage shot = w.snapshot().convertToFormat(QImage::Format_RGB32);
    const QRect area(view->mapTo(&w, QPoint(0, 0)) * shot.devicePixelRatio(),
        view->size() * shot.devicePixelRatio());
    const QImage fromShot = shot.copy(area);
    const QImage fromScreen = w.screen()
                                  ->grabWindow(w.winId(), view->mapTo(&w, QPoint(0, 0)).x(),
                                      view->mapTo(&w, QPoint(0, 0)).y(), view->width(),
                                      view->height())
                                  .toImage()
                                  .convertToFormat(QImage::Format_RGB32)
                                  .scaled(fromShot.size());
    if (qEnvironmentVariableIsSet("KEYPOSE_KEEP_RENDERS")) {
        fromShot.save(qEnvironmentVariable("KEYPOSE_KEEP_RENDERS") + "/view_snapshot.png");
        fromScreen.save(qEnvironmentVariable("KEYPOSE_KEEP_RENDERS") + "/view_screen.png");
    }
    int differing = 0, distinct = 0;
    QRgb first = fromShot.pixel(0, 0);
    for (int y = 0; y < fromShot.height(); y += 2)
        for (int x = 0; x < fromShot.width(); x += 2) {
            const QRgb a = fromShot.pixel(x, y), b = fromScreen.pixel(x, y);
            differing += std::abs(qGray(a) - qGray(b)) > 24;
            distinct += a != first;
        }
    const int samples = (fromShot.height() / 2) * (fromShot.width() / 2);
    QVERIFY2(distinct > samples / 50, "the snapshot's 3-D view area is blank");
    QVERIFY2(differing < samples / 200,
        qPrintable(QStringLiteral("snapshot vs screen: %1 of %2 samples differ")
                .arg(differing)
                .arg(samples)));
}

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("KeyposeTest"));
    TestMainWindow test;
    return QTest::qExec(&test, argc, argv);
}
#include "test_main_window.moc"
