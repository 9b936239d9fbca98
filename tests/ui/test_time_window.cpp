// The clip view's time window (issue 17). First the TimeWindow rules on hand-worked numbers, then
// the clip window on real clips (bvh/13_10.bvh, 20 s; a 5-minute clip made at test time from its
// motion rows repeated): the default range is the whole clip; the wheel zooms about the pointer,
// keeping that time under it; a pan clamps at the ends and turns follow off; every pane shows the
// one range; following keeps the playhead inside while playing; \ (Fit All) restores the whole
// clip; candidates thin out when dense; ghosts are the keyposes inside the window. Needs a GL
// context: run under Xvfb (label "gl").
#include "tests/qt_test_support.h"
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_view.h"
#include "ui/session/playback_controller.h"
#include "ui/views/error_plot.h"
#include "ui/views/scale_space_plot.h"
#include "ui/views/skeleton_view.h"
#include "ui/views/speed_plot.h"
#include "ui/views/time_overview.h"
#include "ui/views/time_plot.h"
#include "ui/views/time_window.h"
#include "ui/views/timeline.h"

#include <QAction>
#include <QApplication>
#include <QFile>
#include <QMenu>
#include <QMenuBar>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QWheelEvent>
#include <QtTest>
#include <cmath>

using namespace keypose;
using namespace keypose::ui;

namespace {

bool openAndWait(MainWindow& w, const QString& path)
{
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(path);
    return QTest::qWaitFor([&] { return !ready.isEmpty() || !failed.isEmpty(); }, 120000)
        && !ready.isEmpty() && !w.clipDocument()->session()->isBusy();
}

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

// A wheel turn of `notches` over `widget` at x (its own coordinates), mid-height.
void wheel(QWidget* widget, double x, double notches, Qt::KeyboardModifiers mods = Qt::NoModifier)
{
    const QPointF at(x, widget->height() / 2.0);
    QWheelEvent event(at, widget->mapToGlobal(at), QPoint(), QPoint(0, int(120 * notches)),
                      Qt::NoButton, mods, Qt::NoScrollPhase, false);
    QApplication::sendEvent(widget, &event);
}

// The whole clip as fit all shows it, from the analysis alone: frames 0 … frames − 1 at fps,
// padded by 1 % of the length, at most 0.5 s (docs/ui.md, "Time window").
QCPRange wholeClip(const Analysis& a)
{
    const double d = (a.frames - 1) / a.fps;
    const double pad = std::min(0.01 * d, 0.5);
    return { -pad, d + pad };
}

bool near(double a, double b, double tolerance = 1e-9) { return std::fabs(a - b) <= tolerance; }

// Every time pane's range (the timeline's through where it draws the clip's frames).
void checkOneRange(ClipView* view)
{
    const QCPRange r = view->timeAxis()->range();
    for (TimePlot* plot : { static_cast<TimePlot*>(view->speedPlot()),
             static_cast<TimePlot*>(view->scaleSpacePlot()),
             static_cast<TimePlot*>(view->errorPlot()) }) {
        QCOMPARE(plot->xAxis->range().lower, r.lower);
        QCOMPARE(plot->xAxis->range().upper, r.upper);
    }
    // The timeline puts a frame at the same x pixel as the plots (shared margins and range).
    const Analysis* a = view->clipDocument()->document()->analysis();
    const int frame = int(std::lround(r.center() * a->fps));
    const double plotX = view->speedPlot()->xAxis->coordToPixel(a->timeOf(frame));
    QVERIFY2(std::fabs(view->timeline()->xOfFrame(frame) - plotX) <= 1.0,
        qPrintable(QStringLiteral("timeline x %1, plot x %2")
                       .arg(view->timeline()->xOfFrame(frame))
                       .arg(plotX)));
}

} // namespace

class TestTimeWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
    void init() { QSettings().clear(); }
    void windowRules();
    void defaultIsTheWholeClipAndWheelZoomsAboutThePointer();
    void panClampsAtTheEndsAndTurnsFollowOff();
    void followKeepsThePlayheadInsideWhilePlaying();
    void fitAllKeyRestoresTheWholeClip();
    void ghostsAreTheKeyposesInTheWindow();
    void denseCandidatesThinOutOnALongClip();
};

void TestTimeWindow::windowRules()
{
    TimeWindow w;
    w.setClip(20.0, 120.0);
    QCOMPARE(w.lower, -0.2); // 1 % of 20 s
    QCOMPARE(w.upper, 20.2);
    QVERIFY(w.showsAll() && w.follow);
    // Zoom ×2 about t = 5: the span halves to 10.2 s and 5 s keeps its fraction 5.2 / 20.4.
    w.zoomAbout(5.0, 2.0);
    QVERIFY(near(w.span(), 10.2));
    QVERIFY(near((5.0 - w.lower) / w.span(), 5.2 / 20.4));
    QVERIFY(!w.showsAll());
    // The narrowest span: 10 frames at 120 fps is under a quarter second, so 0.25 s.
    w.zoomAbout(5.0, 1e6);
    QVERIFY(near(w.span(), 0.25));
    QVERIFY(w.contains(5.0));
    // Zooming out stops at the whole clip.
    w.zoomAbout(5.0, 1e-6);
    QVERIFY(w.showsAll());
    // Pans clamp at the ends with the span kept, and turn follow off.
    w.set(4.0, 6.0);
    w.panBy(-100.0);
    QVERIFY(near(w.lower, -0.2) && near(w.span(), 2.0));
    QVERIFY(!w.follow);
    w.panBy(1e6);
    QVERIFY(near(w.upper, 20.2) && near(w.span(), 2.0));
    // Following pages when the playhead passes 95 % of the span: it lands 10 % in.
    w.follow = true;
    w.set(0.0, 2.0);
    QVERIFY(!w.keepInside(1.8));
    QVERIFY(w.keepInside(1.95));
    QVERIFY(near(w.lower, 1.95 - 0.2) && near(w.span(), 2.0));
    // Backwards (a step back under 5 % of the window, [1.75, 3.75]): 90 % in.
    QVERIFY(!w.keepInside(1.9));
    QVERIFY(w.keepInside(1.8));
    QVERIFY(near(w.lower, 1.8 - 1.8) && near(w.span(), 2.0));
    // Off, it never moves; a jump out of view is revealed, centred.
    w.follow = false;
    QVERIFY(!w.keepInside(10.0));
    QVERIFY(w.reveal(10.0));
    QVERIFY(near(w.lower + w.span() / 2, 10.0));
    // A long clip's pad is at most half a second, so a window at the start shows frame 0.
    w.setClip(3600.0, 120.0);
    QCOMPARE(w.lower, -0.5);
    w.set(-100.0, -70.0);
    QVERIFY(near(w.lower, -0.5) && w.contains(0.0));
    // A 2-frame 30 fps clip: the narrowest span is never more than the whole clip.
    w.setClip(1.0 / 30.0, 30.0);
    w.zoomAbout(0.0, 100.0);
    QVERIFY(w.showsAll());
    // Nonsense is ignored.
    w.setClip(20.0, 120.0);
    w.set(std::nan(""), 3.0);
    w.zoomAbout(1.0, 0.0);
    QVERIFY(w.showsAll());
}

void TestTimeWindow::defaultIsTheWholeClipAndWheelZoomsAboutThePointer()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/13_10.bvh", source);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("13_10.bvh"));
    QVERIFY(QFile::copy(source, path));
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, path));
    ClipView* view = w.clipView();
    const Analysis& a = *view->clipDocument()->document()->analysis();
    QVERIFY((a.frames - 1) / a.fps > 19.0); // the 20-second clip

    // By default: the whole clip, as before the time window; no overview strip.
    const QCPRange all = wholeClip(a);
    QCOMPARE(view->timeAxis()->range().lower, all.lower);
    QCOMPARE(view->timeAxis()->range().upper, all.upper);
    QVERIFY(!view->timeOverview()->isVisible());
    checkOneRange(view);
    // …with every candidate and keypose marker as before: they are far enough apart (counted
    // here) for the thinning never to start on a 20-second clip.
    const double plotWidth
        = view->speedPlot()->width() - TimePlot::kLeftMargin - TimePlot::kRightMargin;
    QVERIFY(plotWidth / double(a.candidates.size()) >= SpeedPlot::kMinCandidateSpacing);
    QVERIFY(view->speedPlot()->candidatesShown());
    QVERIFY(view->speedPlot()->candidatesDrawn() > 0);
    QTRY_VERIFY(view->timeline()->candidatesShown());
    QVERIFY(view->timeline()->keyposeTriangles());

    // The wheel over the speed plot at a third of its width: that time stays under the pointer.
    SpeedPlot* speed = view->speedPlot();
    const double x = speed->axisRect()->left() + speed->axisRect()->width() / 3.0;
    const double before = speed->xAxis->pixelToCoord(x);
    wheel(speed, x, 2.0); // two notches in, 1.25² = 1.5625
    const double span = view->timeAxis()->range().size();
    QVERIFY(near(span, all.size() / 1.5625, 1e-9));
    QVERIFY(near(speed->xAxis->pixelToCoord(x), before, span / speed->axisRect()->width()));
    checkOneRange(view);
    QTRY_VERIFY(view->timeOverview()->isVisible());
    // Over the scale-space plot and the timeline too, about their pointer's time.
    ScaleSpacePlot* scale = view->scaleSpacePlot();
    const double x2 = scale->axisRect()->left() + scale->axisRect()->width() * 0.8;
    const double before2 = scale->xAxis->pixelToCoord(x2);
    wheel(scale, x2, 1.0);
    QVERIFY(near(view->timeAxis()->range().size(), span / 1.25, 1e-9));
    QVERIFY(near(scale->xAxis->pixelToCoord(x2), before2, span / scale->axisRect()->width()));
    checkOneRange(view);
    const double span2 = view->timeAxis()->range().size();
    wheel(view->timeline(), x2, -1.0); // out again
    QVERIFY(near(view->timeAxis()->range().size(), span2 * 1.25, 1e-9));
    checkOneRange(view);
    // The overview marks the span: its edges at the window's times.
    TimeOverview* overview = view->timeOverview();
    const QCPRange r = view->timeAxis()->range();
    QVERIFY(near(overview->timeAt(overview->xOf(r.lower)), r.lower, 1e-9));
    QVERIFY(overview->xOf(r.upper) - overview->xOf(r.lower)
        < 0.8 * (overview->width() - TimePlot::kLeftMargin - TimePlot::kRightMargin));
}

void TestTimeWindow::panClampsAtTheEndsAndTurnsFollowOff()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/13_10.bvh", source);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("13_10.bvh"));
    QVERIFY(QFile::copy(source, path));
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, path));
    ClipView* view = w.clipView();
    const QCPRange all = wholeClip(*view->clipDocument()->document()->analysis());
    QAction* follow = w.findChild<QAction*>(QStringLiteral("actionFollowPlayhead"));
    QVERIFY(follow && follow->isChecked());
    view->timeAxis()->setRange(QCPRange(8.0, 11.0));
    SpeedPlot* speed = view->speedPlot();

    // A right-button drag to the right shows earlier time: 3 s over ~1/3 of the plot per move.
    const int y = speed->axisRect()->center().y();
    const auto send = [&](QEvent::Type type, int x, Qt::MouseButtons buttons) {
        QMouseEvent e(type, QPointF(x, y), speed->mapToGlobal(QPointF(x, y)),
            type == QEvent::MouseMove ? Qt::NoButton : Qt::RightButton, buttons, Qt::NoModifier);
        QApplication::sendEvent(speed, &e);
    };
    const int x0 = TimePlot::kLeftMargin + 10;
    send(QEvent::MouseButtonPress, x0, Qt::RightButton);
    const double perPixel = 3.0 / speed->axisRect()->width();
    send(QEvent::MouseMove, x0 + 100, Qt::RightButton);
    QVERIFY(near(view->timeAxis()->range().lower, 8.0 - 100 * perPixel, 1e-9));
    QVERIFY2(!follow->isChecked(), "a pan by hand turns follow off");
    for (int i = 1; i <= 60; ++i)
        send(QEvent::MouseMove, x0 + 100 + 100 * i, Qt::RightButton);
    send(QEvent::MouseButtonRelease, x0 + 6100, Qt::NoButton);
    QCOMPARE(view->timeAxis()->range().lower, all.lower); // clamped at the start, span kept
    QVERIFY(near(view->timeAxis()->range().size(), 3.0, 1e-9));
    checkOneRange(view);

    // Shift+wheel pans later, 10 % of the span a notch; it clamps at the end.
    wheel(speed, 400, -1.0, Qt::ShiftModifier);
    QVERIFY(near(view->timeAxis()->range().lower, all.lower + 0.3, 1e-9));
    for (int i = 0; i < 100; ++i)
        wheel(speed, 400, -1.0, Qt::ShiftModifier);
    QCOMPARE(view->timeAxis()->range().upper, all.upper);
    QVERIFY(near(view->timeAxis()->range().size(), 3.0, 1e-9));
    checkOneRange(view);

    // A drag in the overview moves the span's centre with the pointer.
    TimeOverview* overview = view->timeOverview();
    QTRY_VERIFY(overview->isVisible());
    const double target = 6.0;
    QTest::mousePress(overview, Qt::LeftButton, {}, QPoint(int(overview->xOf(target)), 10));
    QVERIFY(near(view->timeAxis()->range().center(), overview->timeAt(int(overview->xOf(target))),
        1e-9));
    QTest::mouseRelease(overview, Qt::LeftButton, {}, QPoint(int(overview->xOf(target)), 10));
}

void TestTimeWindow::followKeepsThePlayheadInsideWhilePlaying()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/13_10.bvh", source);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("13_10.bvh"));
    QVERIFY(QFile::copy(source, path));
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, path));
    ClipView* view = w.clipView();
    const Analysis* a = view->clipDocument()->document()->analysis();
    PlaybackController* playback = view->clipDocument()->playback();
    QAction* follow = w.findChild<QAction*>(QStringLiteral("actionFollowPlayhead"));
    playback->seekFrame(0);
    view->timeAxis()->setRange(QCPRange(0.0, 2.0));
    view->timeAxis()->panBy(-1.0); // follow off by a pan (clamped at the start)
    QVERIFY(!follow->isChecked());

    // Play turns follow on; while playing, after the view handled each frame, it is in view.
    int outside = 0, frames = 0;
    QList<double> lowers;
    auto watch = connect(playback, &PlaybackController::frameChanged, this, [&](int frame) {
        const QCPRange r = view->timeAxis()->range();
        const double t = a->timeOf(frame);
        ++frames;
        outside += (t < r.lower || t > r.upper);
        if (lowers.isEmpty() || lowers.back() != r.lower)
            lowers << r.lower;
    });
    playback->setRate(4.0);
    playback->setPlaying(true);
    QVERIFY(follow->isChecked());
    QTRY_VERIFY_WITH_TIMEOUT(a->timeOf(playback->frame()) > 9.0 || !playback->isPlaying(), 10000);
    QVERIFY(frames > 10);
    QCOMPARE(outside, 0);
    QVERIFY2(lowers.size() >= 3, "the window paged along at least twice");
    QVERIFY(near(view->timeAxis()->range().size(), 2.0, 1e-9));

    // A pan by hand while playing: follow is off and the window stays while the playhead goes.
    wheel(view->speedPlot(), 400, 1.0, Qt::ShiftModifier); // a notch back
    QVERIFY(!follow->isChecked());
    const QCPRange held = view->timeAxis()->range();
    const int start = playback->frame();
    QTRY_VERIFY_WITH_TIMEOUT(a->timeOf(playback->frame()) > held.upper + 0.5
            || playback->frame() < start, 10000);
    QCOMPARE(view->timeAxis()->range().lower, held.lower);
    // P turns it on again: the playhead is shown at once.
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    QTest::keyClick(&w, Qt::Key_P);
    QVERIFY(follow->isChecked());
    QVERIFY(view->timeAxis()->range().contains(a->timeOf(playback->frame())));
    playback->setPlaying(false);
    disconnect(watch);

    // Not playing, a jump out of view (a keypose far away) centres the window on it.
    view->timeAxis()->setRange(QCPRange(0.0, 2.0));
    playback->seekFrame(a->frames - 1);
    QVERIFY(view->timeAxis()->range().contains(a->timeOf(a->frames - 1)));
}

void TestTimeWindow::fitAllKeyRestoresTheWholeClip()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/13_10.bvh", source);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("13_10.bvh"));
    QVERIFY(QFile::copy(source, path));
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, path));
    ClipView* view = w.clipView();
    const QCPRange all = wholeClip(*view->clipDocument()->document()->analysis());
    // In the View menu, with its key shown.
    QAction* fit = w.findChild<QAction*>(QStringLiteral("actionFitAll"));
    QVERIFY(fit);
    QCOMPARE(fit->shortcut(), QKeySequence(Qt::Key_Backslash));
    bool inViewMenu = false;
    for (QAction* menu : w.menuBar()->actions())
        if (menu->menu() && menu->menu()->title().remove('&') == QStringLiteral("View"))
            inViewMenu = menu->menu()->actions().contains(fit)
                && menu->menu()->actions().contains(
                    w.findChild<QAction*>(QStringLiteral("actionFollowPlayhead")));
    QVERIFY(inViewMenu);

    view->timeAxis()->setRange(QCPRange(3.0, 4.0));
    QTRY_VERIFY(view->timeOverview()->isVisible());
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    QTest::keyClick(&w, Qt::Key_Backslash);
    QCOMPARE(view->timeAxis()->range().lower, all.lower);
    QCOMPARE(view->timeAxis()->range().upper, all.upper);
    checkOneRange(view);
    QTRY_VERIFY(!view->timeOverview()->isVisible());
    // Double click in a plot does the same.
    view->timeAxis()->setRange(QCPRange(3.0, 4.0));
    QTest::mouseDClick(view->speedPlot(), Qt::LeftButton, {}, QPoint(300, 40));
    QCOMPARE(view->timeAxis()->range().upper, all.upper);
}

void TestTimeWindow::ghostsAreTheKeyposesInTheWindow()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/13_10.bvh", source);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("13_10.bvh"));
    QVERIFY(QFile::copy(source, path));
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, path));
    ClipView* view = w.clipView();
    const Analysis* a = view->clipDocument()->document()->analysis();
    const std::vector<int> keys = view->clipDocument()->document()->keyposes();
    QVERIFY(keys.size() >= 6);
    // At fit all every keypose, as before.
    QCOMPARE(view->ghostCandidates(), keys);
    // Zoomed to 4 s around the middle keypose: those whose time is in the window, counted here.
    const int mid = keys[keys.size() / 2];
    view->clipDocument()->playback()->seekFrame(mid);
    view->timeAxis()->setRange(QCPRange(a->timeOf(mid) - 2.0, a->timeOf(mid) + 2.0));
    const QCPRange r = view->timeAxis()->range();
    QVERIFY(near(r.size(), 4.0, 1e-9));
    std::vector<int> inside;
    for (int k : keys)
        if (k / a->fps >= r.lower && k / a->fps <= r.upper)
            inside.push_back(k);
    QVERIFY(inside.size() < keys.size());
    QCOMPARE(view->ghostCandidates(), inside);
    auto* skeleton = qobject_cast<SkeletonView*>(view->skeletonWidget());
    QVERIFY(skeleton);
    for (int g : skeleton->ghostFrames())
        QVERIFY2(std::binary_search(inside.begin(), inside.end(), g), "a ghost outside the window");
    QVERIFY(!skeleton->ghostFrames().empty());
    QCOMPARE(skeleton->maxGhosts(), SkeletonView::kMaxGhosts); // 26 keyposes: all, as before
    // An edit inside the window is a ghost at once.
    int free = -1;
    for (int f = int(std::ceil((a->timeOf(mid) - 1.5) * a->fps)); f < mid; ++f)
        if (!view->clipDocument()->document()->isKeypose(f)) {
            free = f;
            break;
        }
    QVERIFY(free >= 0);
    view->clipDocument()->playback()->seekFrame(free);
    view->addKeyposeAtCurrentFrame();
    const std::vector<int>& now = view->ghostCandidates();
    QVERIFY(std::find(now.begin(), now.end(), free) != now.end());
}

void TestTimeWindow::denseCandidatesThinOutOnALongClip()
{
    // A 5-minute clip derived at test time: 13_10's motion rows repeated 15 times.
    KEYPOSE_QREQUIRE_MOCAP("bvh/13_10.bvh", source);
    QFile in(source);
    QVERIFY(in.open(QIODevice::ReadOnly));
    const QByteArray text = in.readAll();
    const int motion = text.indexOf("MOTION");
    QVERIFY(motion > 0);
    QList<QByteArray> lines = text.mid(motion).trimmed().split('\n');
    QVERIFY(lines.size() > 100);
    const QByteArray frameTime = lines[2].trimmed();
    const QList<QByteArray> rows = lines.mid(3);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("long.bvh"));
    {
        QFile out(path);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(text.left(motion));
        out.write("MOTION\nFrames: " + QByteArray::number(rows.size() * 15) + "\n" + frameTime
            + "\n");
        for (int r = 0; r < 15; ++r)
            for (const QByteArray& row : rows)
                out.write(row.trimmed() + "\n");
    }
    MainWindow w;
    QVERIFY(showWindow(w));
    QVERIFY(openAndWait(w, path));
    ClipView* view = w.clipView();
    const Analysis* a = view->clipDocument()->document()->analysis();
    QVERIFY((a->frames - 1) / a->fps > 290.0);
    SpeedPlot* speed = view->speedPlot();
    // What "readable" means, counted here: candidates in view per pixel of the plot.
    const auto spacing = [&] {
        const QCPRange r = view->timeAxis()->range();
        int n = 0;
        for (const Candidate& c : a->candidates)
            n += r.contains(a->timeOf(c.frame));
        return double(speed->width() - TimePlot::kLeftMargin - TimePlot::kRightMargin)
            / std::max(1, n);
    };
    const auto drawnCandidates = [&] { return speed->candidatesDrawn(); };
    QTRY_VERIFY(speed->isVisible());
    QTRY_VERIFY(!speed->candidatesShown());
    QVERIFY2(spacing() < SpeedPlot::kMinCandidateSpacing, "5 minutes at fit all are dense");
    QCOMPARE(drawnCandidates(), 0);
    QTRY_VERIFY(!view->timeline()->candidatesShown());
    QVERIFY(!view->timeline()->keyposeTriangles());
    // Zoomed to 30 s they are drawn again (one per 4-px cell), and the keyposes as triangles.
    view->timeAxis()->setRange(QCPRange(100.0, 130.0));
    QVERIFY(spacing() >= SpeedPlot::kMinCandidateSpacing);
    QVERIFY(speed->candidatesShown());
    QVERIFY(drawnCandidates() > 0);
    QTRY_VERIFY(view->timeline()->candidatesShown());
    QVERIFY(view->timeline()->keyposeTriangles());
    // Ghosts on a clip with more keyposes than the view's limit: at most kLongClipGhosts, all in
    // the window, the nearest the playhead (within the view's ±10 s).
    const std::vector<int>& keys = view->clipDocument()->document()->keyposes();
    QVERIFY(int(keys.size()) > SkeletonView::kMaxGhosts);
    auto* skeleton = qobject_cast<SkeletonView*>(view->skeletonWidget());
    QVERIFY(skeleton);
    QCOMPARE(skeleton->maxGhosts(), ClipView::kLongClipGhosts);
    view->clipDocument()->playback()->seekFrame(int(115.0 * a->fps));
    const std::vector<int> ghosts = skeleton->ghostFrames();
    QVERIFY(!ghosts.empty() && int(ghosts.size()) <= ClipView::kLongClipGhosts);
    for (int g : ghosts)
        QVERIFY(view->timeAxis()->range().contains(a->timeOf(g)));
}

QTEST_MAIN(TestTimeWindow)
#include "test_time_window.moc"
