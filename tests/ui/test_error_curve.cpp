// The clip view's reconstruction-error curve (issue 18): off by default and not computed while
// off; View ▸ Reconstruction Error Curve shows it with one point per analysed frame, zero at
// every keypose; removing a keypose changes it (no longer zero there) and undo brings back the
// same curve; the toggle is remembered like the other view toggles. A real clip (bvh/07_01.bvh)
// copied into a temporary folder. Needs a GL context: run under Xvfb (label "gl").
#include "tests/qt_test_support.h"
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_view.h"
#include "ui/session/playback_controller.h"
#include "ui/views/error_plot.h"

#include <QAction>
#include <QApplication>
#include <QFile>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>

using namespace keypose;
using namespace keypose::ui;

namespace {

bool openAndWait(MainWindow& w, const QString& path)
{
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(path);
    return QTest::qWaitFor([&] { return !ready.isEmpty() || !failed.isEmpty(); }, 60000)
        && !ready.isEmpty() && !w.clipDocument()->session()->isBusy();
}

std::vector<double> drawnCurve(ErrorPlot* plot)
{
    std::vector<double> out;
    for (auto it = plot->graph(0)->data()->constBegin(); it != plot->graph(0)->data()->constEnd();
         ++it)
        out.push_back(it->value);
    return out;
}

} // namespace

class TestErrorCurve : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
    void init() { QSettings().clear(); }
    void toggleShowsOnePointPerFrameAndFollowsEdits();
};

void TestErrorCurve::toggleShowsOnePointPerFrameAndFollowsEdits()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("07_01.bvh"));
    QVERIFY(QFile::copy(source, path));
    {
        MainWindow w;
        w.setInteractive(false);
        w.resize(1400, 900);
        w.show();
        QVERIFY(openAndWait(w, path));
        ErrorPlot* plot = w.clipView()->errorPlot();
        auto* toggle = w.findChild<QAction*>(QStringLiteral("actionErrorCurve"));
        QVERIFY(plot && toggle);
        QVERIFY2(!toggle->isChecked() && !plot->isVisible(), "off by default");
        QTest::qWait(50);
        QCOMPARE(plot->pointCount(), 0); // not computed while off

        toggle->trigger();
        QVERIFY(plot->isVisible());
        KeyposeDocument* doc = w.clipDocument()->document();
        const Analysis* a = doc->analysis();
        const int frames = a->lastFrame - a->firstFrame + 1;
        QTRY_COMPARE(plot->pointCount(), frames);
        const std::vector<double> before = drawnCurve(plot);
        QVERIFY(doc->keyposes().size() >= 3);
        for (int k : doc->keyposes())
            QCOMPARE(before[k - a->firstFrame], 0.0);
        QVERIFY(*std::max_element(before.begin(), before.end()) > 0.0);

        // Remove the middle keypose: the curve is no longer zero there.
        const int k = doc->keyposes()[doc->keyposes().size() / 2];
        w.clipDocument()->playback()->seekFrame(k);
        QSignalSpy changed(plot, &ErrorPlot::curveChanged);
        w.clipView()->removeKeypose();
        QVERIFY(!doc->isKeypose(k));
        QTRY_VERIFY(!changed.isEmpty());
        const std::vector<double> after = drawnCurve(plot);
        QCOMPARE(int(after.size()), frames);
        QVERIFY2(
            after[k - a->firstFrame] > 0.0, "the removed keypose is no longer rebuilt exactly");
        QVERIFY(after != before);
        // Frames outside the two spans next to it are rebuilt as before.
        QCOMPARE(after.front(), before.front());
        QCOMPARE(after.back(), before.back());

        changed.clear();
        doc->undoStack()->undo();
        QTRY_VERIFY(!changed.isEmpty());
        QCOMPARE(drawnCurve(plot), before);

        // The background path (a long clip's) draws the same curve, after the UI thread went on.
        plot->setSyncLimit(0);
        changed.clear();
        w.clipView()->removeKeypose();
        QTRY_VERIFY(!changed.isEmpty());
        QCOMPARE(drawnCurve(plot), after);
        QVERIFY(!plot->isComputing());
    }
    // Remembered like the other view toggles.
    MainWindow again;
    QVERIFY(again.findChild<QAction*>(QStringLiteral("actionErrorCurve"))->isChecked());
    QVERIFY(again.clipView()->errorPlot()->isActive());
}

QTEST_MAIN(TestErrorCurve)
#include "test_error_curve.moc"
