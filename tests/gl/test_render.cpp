// GL rendering tests: a reference image, PNG export, the interactive view, its cached playback
// path against a full redraw, the ghost window, the keypose strip, degenerate clips.
// Run under Xvfb. A test run never writes the reference image: `script/update-references`
// (keypose_gl_tests --update-references) does, on purpose; a missing one fails under CI=true.
#include "core/formats/clip_loader.h"
#include "core/keypose/edits.h"
#include "core/model/demo_clip.h"
#include "ui/export/thumbnail_renderer.h"
#include "core/kinematics/forward_kinematics.h"
#include "ui/render/camera.h"
#include "ui/render/gl_format.h"
#include "ui/render/skeleton_mesh.h"
#include "ui/views/keypose_strip.h"
#include "ui/views/skeleton_view.h"
#include "tests/qt_test_support.h"

#ifdef KEYPOSE_HAVE_THUMBNAILS_CMD
#include "app/thumbnails_command.h"
#endif

#include <QApplication>
#include <QDir>
#include <QMouseEvent>
#include <QProcess>
#include <QSignalSpy>
#include <QScreen>
#include <QTemporaryDir>
#include <QVBoxLayout>
#include <QTimer>
#include <QWindow>
#include <QtTest>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>

using namespace keypose;
using namespace keypose::ui;

namespace {

double variance(const QImage& image)
{
    double sum = 0, sum2 = 0;
    const int n = image.width() * image.height();
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const double g = qGray(image.pixel(x, y));
            sum += g;
            sum2 += g * g;
        }
    const double mean = sum / n;
    return sum2 / n - mean * mean;
}

struct Difference {
    double meanAbs = 0; // per channel, 0..255
    double fractionDiffering = 0; // pixels with any channel off by more than 24
};

Difference compare(const QImage& a, const QImage& b)
{
    Difference d;
    const QImage x = a.convertToFormat(QImage::Format_ARGB32);
    const QImage y = b.convertToFormat(QImage::Format_ARGB32);
    if (x.size() != y.size())
        return { 255, 1 };
    double total = 0;
    int differing = 0;
    for (int r = 0; r < x.height(); ++r)
        for (int c = 0; c < x.width(); ++c) {
            const QRgb p = x.pixel(c, r), q = y.pixel(c, r);
            const int dr = std::abs(qRed(p) - qRed(q)), dg = std::abs(qGreen(p) - qGreen(q)),
                      db = std::abs(qBlue(p) - qBlue(q));
            total += dr + dg + db;
            differing += std::max({ dr, dg, db }) > 24;
        }
    const double n = double(x.width()) * x.height();
    d.meanAbs = total / (3 * n);
    d.fractionDiffering = differing / n;
    return d;
}

const char* kReferenceName = "07_01_f120_side.png";

QString referencePath()
{
    return QStringLiteral(KEYPOSE_GL_REFERENCE_DIR) + "/" + kReferenceName;
}

// The picture the reference holds: 07_01 frame 120, side view, 256x256.
QImage renderReferencePicture(const Clip& clip)
{
    ThumbnailRenderer renderer;
    ThumbnailOptions options;
    options.size = QSize(256, 256);
    options.sideView = true;
    return renderer.render(clip, 120, options);
}

QImage grabAfterDraw(SkeletonView& view)
{
    QSignalSpy spy(&view, &SkeletonView::frameDrawn);
    view.requestFrame();
    if (!spy.wait(5000))
        return {};
    return view.grabFramebuffer();
}

} // namespace

class GlTests : public QObject {
    Q_OBJECT
private slots:
    void renderMatchesReference();
    void exportWritesPngs();
    void exportRunsInTheBackground();
    void viewCameraThumbnailsFrameEachPose();
    void viewDrawsAndInteracts_data();
    void viewDrawsAndInteracts();
    void surfaceShowsTheGrabbedPicture_data();
    void surfaceShowsTheGrabbedPicture();
    void nativeWindowHandsInputToTheView();
    void meshesWindOutsideClockwise();
    void degenerateClips_data();
    void degenerateClips();
    void stripRendersThumbnails();
    void stripRendersOnlyWhatIsInView();
    void stripFollowsThePalette();
    void cachedPlaybackMatchesFullRedraw_data();
    void cachedPlaybackMatchesFullRedraw();
    void ghostsStayNearTheCurrentTime();
    void thumbnailsCommand();
    void headlessThumbnailsMatchX();
};

void GlTests::renderMatchesReference()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    ThumbnailRenderer renderer;
    ThumbnailOptions options;
    options.size = QSize(256, 256);
    options.sideView = true;
    const QImage image = renderReferencePicture(clip);
    QCOMPARE(image.size(), QSize(256, 256));
    // Never written here: a test that writes its own reference cannot fail.
    const QString reference = referencePath();
    const QImage expected(reference);
    if (expected.isNull()) {
        const QString why = "no reference image " + reference
            + " (make it on purpose with script/update-references)";
        if (keypose::test::inCi())
            QFAIL(qPrintable(why));
        QSKIP(qPrintable(why));
    }
    const Difference d = compare(image, expected);
    qInfo("reference difference: mean %.3f per channel, %.3f%% pixels differ", d.meanAbs,
        100 * d.fractionDiffering);
    // Tolerance for rasteriser differences (another Mesa version, another MSAA pattern).
    QVERIFY2(d.meanAbs < 2.0, qPrintable(QString::number(d.meanAbs)));
    QVERIFY2(d.fractionDiffering < 0.02, qPrintable(QString::number(d.fractionDiffering)));
    // The reference is not blank: a skeleton is drawn on the background.
    QVERIFY(variance(image) > 20.0);
    // A different frame must not pass the same comparison.
    const Difference other = compare(renderer.render(clip, 200, options), expected);
    QVERIFY(other.fractionDiffering > 0.01);
}

void GlTests::exportWritesPngs()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    ThumbnailOptions options;
    options.size = QSize(200, 160);
    const std::vector<int> frames = { 56, 120, 186, 249 };
    const QStringList files = exportThumbnails(clip, frames, dir.path(), options, true);
    QCOMPARE(files.size(), 5);
    QVERIFY(QFileInfo::exists(dir.filePath("07_01_056.png")));
    QVERIFY(QFileInfo::exists(dir.filePath("07_01_249.png")));
    QVERIFY(QFileInfo::exists(dir.filePath("sheet.png")));
    std::vector<QImage> images;
    for (int i = 0; i < 4; ++i) {
        QImage image(files[i]);
        QCOMPARE(image.size(), QSize(200, 160));
        QVERIFY2(variance(image) > 20.0, qPrintable(files[i]));
        images.push_back(image);
    }
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
            QVERIFY2(compare(images[i], images[j]).fractionDiffering > 0.005,
                qPrintable(files[i] + " vs " + files[j]));
    const QImage sheet(dir.filePath("sheet.png"));
    QVERIFY(sheet.width() >= 2 * 200 && sheet.height() >= 2 * 160);
    QVERIFY(variance(sheet) > 20.0);
    if (qEnvironmentVariableIsSet("KEYPOSE_KEEP_RENDERS")) {
        const QString keep = qEnvironmentVariable("KEYPOSE_KEEP_RENDERS");
        QDir().mkpath(keep);
        for (const QString& f : files)
            QFile::copy(f, keep + "/" + QFileInfo(f).fileName());
    }
}

// "Same camera as the 3-D view": the view's direction and field of view, aimed at each pose.
// From the front and from above the same frame looks different, and a pose far along the walk
// is as centred and as large as one near the start.
// The background export writes the same files as the synchronous one while the event loop
// keeps running (a timer ticks during it), even after the caller let go of its clip.
void GlTests::exportRunsInTheBackground()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    auto clip = std::make_shared<const Clip>(loadClip(path.toStdString()));
    QTemporaryDir here, there;
    ThumbnailOptions options;
    options.size = QSize(160, 160);
    const std::vector<int> frames = { 56, 120, 186, 249 };
    const QStringList expected = exportThumbnails(*clip, frames, here.path(), options, true);
    int ticks = 0;
    QTimer timer;
    QObject::connect(&timer, &QTimer::timeout, [&] { ++ticks; });
    timer.start(5);
    std::atomic<int> reported { 0 };
    QFuture<QStringList> future = exportThumbnailsInBackground(clip, frames, there.path(),
        options, true, [&](int done, int) {
            reported = done;
            return true;
        });
    clip.reset(); // the export holds its own reference
    QTRY_VERIFY_WITH_TIMEOUT(future.isFinished(), 30000);
    QVERIFY(ticks > 0);
    QCOMPARE(reported.load(), 4);
    const QStringList files = future.result();
    QCOMPARE(files.size(), expected.size());
    for (int i = 0; i < files.size(); ++i) {
        QCOMPARE(QFileInfo(files[i]).fileName(), QFileInfo(expected[i]).fileName());
        QVERIFY(compare(QImage(files[i]), QImage(expected[i])).fractionDiffering < 0.001);
    }
    // Cancelled: stops before the next image and reports it.
    QTemporaryDir third;
    QFuture<QStringList> cancelled = exportThumbnailsInBackground(
        std::make_shared<const Clip>(loadClip(path.toStdString())), frames, third.path(), options,
        false, [](int done, int) { return done < 2; });
    QTRY_VERIFY_WITH_TIMEOUT(cancelled.isFinished(), 30000);
    QVERIFY_THROWS_EXCEPTION(std::runtime_error, cancelled.result());
    QCOMPARE(QDir(third.path()).entryList({ "*.png" }).size(), 2);
}

void GlTests::viewCameraThumbnailsFrameEachPose()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    ThumbnailRenderer renderer;
    const auto render = [&](float yaw, float pitch, int frame) {
        OrbitCamera camera;
        camera.yawDegrees = yaw;
        camera.pitchDegrees = pitch;
        camera.fovYDegrees = 35.f;
        camera.target = QVector3D(0, 0, 0); // wherever the user left it: not used for aiming
        camera.distance = 5.f;
        ThumbnailOptions options;
        options.size = QSize(200, 160);
        options.sideView = false;
        const QMatrix4x4 view = camera.viewMatrix();
        std::copy(view.constData(), view.constData() + 16, options.viewMatrix);
        options.fovYDegrees = camera.fovYDegrees;
        return renderer.render(clip, frame, options);
    };
    // The bounding box of the pixels that are not the background (top-left corner colour).
    const auto drawn = [](const QImage& image) {
        const QRgb bg = image.pixel(0, 0);
        QRect box;
        for (int y = 0; y < image.height(); ++y)
            for (int x = 0; x < image.width(); ++x) {
                const QRgb p = image.pixel(x, y);
                if (std::abs(qGray(p) - qGray(bg)) > 40)
                    box |= QRect(x, y, 1, 1);
            }
        return box;
    };
    const QImage front = render(0.f, 10.f, 30);
    const QImage above = render(0.f, 70.f, 30);
    QVERIFY(compare(front, above).fractionDiffering > 0.02);
    for (const int frame : { 30, 290 }) {
        const QImage image = render(35.f, 15.f, frame);
        if (qEnvironmentVariableIsSet("KEYPOSE_KEEP_RENDERS"))
            image.save(qEnvironmentVariable("KEYPOSE_KEEP_RENDERS")
                + QStringLiteral("/view_camera_%1.png").arg(frame));
        const QRect box = drawn(image);
        QVERIFY2(!box.isEmpty(), qPrintable(QStringLiteral("frame %1 blank").arg(frame)));
        const QPointF offset = QPointF(box.center()) - QPointF(image.rect().center());
        QVERIFY2(std::abs(offset.x()) < 0.2 * image.width()
                && std::abs(offset.y()) < 0.25 * image.height(),
            qPrintable(QStringLiteral("frame %1: pose at %2,%3 %4x%5")
                    .arg(frame)
                    .arg(box.x())
                    .arg(box.y())
                    .arg(box.width())
                    .arg(box.height())));
        QVERIFY2(box.height() > 0.4 * image.height(),
            qPrintable(QStringLiteral("frame %1: pose %2 px high").arg(frame).arg(box.height())));
    }
}

// The view's two GL surfaces (ui/views/skeleton_view.h) run the same tests.
void addSurfaceRows()
{
    QTest::addColumn<int>("kind");
    QTest::newRow("window") << int(SkeletonView::SurfaceKind::Window);
    QTest::newRow("widget") << int(SkeletonView::SurfaceKind::Widget);
}

void GlTests::viewDrawsAndInteracts_data()
{
    addSurfaceRows();
}

void GlTests::viewDrawsAndInteracts()
{
    QFETCH(int, kind);
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    SkeletonView view { SkeletonView::SurfaceKind(kind) };
    QCOMPARE(int(view.surfaceKind()), kind);
    QCOMPARE(view.nativeWindow() != nullptr, kind == int(SkeletonView::SurfaceKind::Window));
    view.resize(480, 360);
    view.setClip(&clip);
    view.setKeyposeFrames({ 56, 120, 186, 249 });
    view.setFrame(120);
    QSignalSpy drawn(&view, &SkeletonView::frameDrawn);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QVERIFY(drawn.count() > 0 || drawn.wait(5000));
    view.frameSkeleton();
    const QImage a = grabAfterDraw(view);
    QVERIFY(!a.isNull());
    QVERIFY(variance(a) > 20.0);

    // Left drag orbits.
    const QPointF p0(200, 180), p1(320, 150);
    QMouseEvent press(QEvent::MouseButtonPress, p0, view.mapToGlobal(p0), Qt::LeftButton,
        Qt::LeftButton, Qt::NoModifier);
    QMouseEvent move(
        QEvent::MouseMove, p1, view.mapToGlobal(p1), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QCoreApplication::sendEvent(&view, &press);
    const QMatrix4x4 before = view.viewMatrix();
    QCoreApplication::sendEvent(&view, &move);
    QVERIFY(!qFuzzyCompare(before, view.viewMatrix()));
    const QImage b = grabAfterDraw(view);
    QVERIFY(compare(a, b).fractionDiffering > 0.01);

    // Wheel zooms in.
    QWheelEvent wheel(QPointF(240, 180), view.mapToGlobal(QPointF(240, 180)), QPoint(),
        QPoint(0, 360), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
    QCoreApplication::sendEvent(&view, &wheel);
    const QImage c = grabAfterDraw(view);
    QVERIFY(compare(b, c).fractionDiffering > 0.01);

    // Ghosts toggle changes the picture; follow-root keeps working.
    view.setGhostsVisible(false);
    const QImage noGhosts = grabAfterDraw(view);
    QVERIFY(compare(c, noGhosts).fractionDiffering > 0.001);
    view.setFollowRoot(true);
    view.setFrame(300);
    QVERIFY(!grabAfterDraw(view).isNull());
    if (qEnvironmentVariableIsSet("KEYPOSE_KEEP_RENDERS")) {
        const QString keep = qEnvironmentVariable("KEYPOSE_KEEP_RENDERS");
        a.save(keep + "/view_a.png");
        c.save(keep + "/view_zoomed.png");
    }
}

void GlTests::surfaceShowsTheGrabbedPicture_data()
{
    addSurfaceRows();
}

// What is on the screen (read back from the X server, the native window included) is the
// picture grabFramebuffer() returns once the view rests, and both surfaces show the same one.
void GlTests::surfaceShowsTheGrabbedPicture()
{
    QFETCH(int, kind);
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    QWidget top;
    auto* layout = new QVBoxLayout(&top);
    layout->setContentsMargins(0, 0, 0, 0);
    auto* view = new SkeletonView(SkeletonView::SurfaceKind(kind));
    layout->addWidget(view);
    top.resize(400, 300);
    view->setClip(&clip);
    view->setKeyposeFrames({ 56, 120, 186, 249 });
    view->setFrame(120);
    QSignalSpy drawn(view, &SkeletonView::frameDrawn);
    top.show();
    QVERIFY(QTest::qWaitForWindowExposed(&top));
    // The fast frame, then the antialiased still frame 150 ms later.
    QTRY_VERIFY_WITH_TIMEOUT(drawn.count() >= 2, 20000);
    keypose::test::waitUntilViewRests(drawn);
    const QImage grabbed = view->grabFramebuffer().convertToFormat(QImage::Format_RGB32);
    QCOMPARE(grabbed.size(), view->size() * view->devicePixelRatioF());
    QVERIFY(variance(grabbed) > 20.0);
    const QPoint origin = view->mapTo(&top, QPoint(0, 0));
    const QImage screen = top.screen()
                              ->grabWindow(top.winId(), origin.x(), origin.y(), view->width(),
                                  view->height())
                              .toImage()
                              .convertToFormat(QImage::Format_RGB32)
                              .scaled(grabbed.size());
    const Difference d = compare(screen, grabbed);
    qInfo("screen vs grab: %.4f%% of pixels differ, mean %.3f per channel",
        100 * d.fractionDiffering, d.meanAbs);
    QVERIFY2(d.fractionDiffering < 0.002,
        qPrintable(QStringLiteral("screen vs grab: %1 of pixels differ, mean %2")
                .arg(d.fractionDiffering)
                .arg(d.meanAbs)));
    // The other surface draws the same picture.
    SkeletonView other(kind == int(SkeletonView::SurfaceKind::Window)
            ? SkeletonView::SurfaceKind::Widget
            : SkeletonView::SurfaceKind::Window);
    other.resize(view->size());
    other.setClip(&clip);
    other.setKeyposeFrames({ 56, 120, 186, 249 });
    other.setFrame(120);
    QSignalSpy otherDrawn(&other, &SkeletonView::frameDrawn);
    other.show();
    QVERIFY(QTest::qWaitForWindowExposed(&other));
    QTRY_VERIFY_WITH_TIMEOUT(otherDrawn.count() >= 1, 5000);
    const QImage second = other.grabFramebuffer().convertToFormat(QImage::Format_RGB32);
    QVERIFY(compare(second, grabbed).fractionDiffering < 0.001);
}

// The native window takes no keyboard focus and hands mouse input to the view.
void GlTests::nativeWindowHandsInputToTheView()
{
    const Clip demo = makeDemoClip(2.0);
    SkeletonView view(SkeletonView::SurfaceKind::Window);
    view.resize(320, 240);
    view.setClip(&demo);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QWindow* window = view.nativeWindow();
    QVERIFY(window);
    QVERIFY(window->flags() & Qt::WindowDoesNotAcceptFocus);
    const QMatrix4x4 before = view.viewMatrix();
    QTest::mousePress(window, Qt::LeftButton, Qt::NoModifier, QPoint(100, 100));
    QTest::mouseMove(window, QPoint(180, 90));
    QTest::mouseRelease(window, Qt::LeftButton, Qt::NoModifier, QPoint(180, 90));
    QVERIFY(!qFuzzyCompare(before, view.viewMatrix()));
    QVERIFY(view.hasFocus() || !view.isActiveWindow());
    const QMatrix4x4 orbited = view.viewMatrix();
    QWheelEvent wheel(QPointF(160, 120), window->mapToGlobal(QPointF(160, 120)), QPoint(),
        QPoint(0, 240), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
    QCoreApplication::sendEvent(window, &wheel);
    QVERIFY(!qFuzzyCompare(orbited, view.viewMatrix()));
}

// Ghosts are drawn with back faces culled and glFrontFace(GL_CW): every triangle of every
// mesh (bones through their mirrored frame, spheres, ghosts' low detail) must wind its
// outside clockwise, i.e. (c - a) x (b - a) agrees with the outward vertex normals.
void GlTests::meshesWindOutsideClockwise()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    const SceneMetrics metrics = measureClip(clip);
    const SkeletonMeshBuilder builder(clip.skeleton, metrics);
    for (const bool low : { false, true }) {
        PoseStyle style;
        style.lowDetail = low;
        style.ghost = low;
        InstanceBatch batch;
        Pose pose;
        for (int f : { 0, 120, 249 }) {
            computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
            builder.appendPose(pose, style, batch);
        }
        QVERIFY(batch.indices.size() > 300);
        const auto vertex = [&](std::uint32_t i) {
            const float* v = &batch.vertices[i * InstanceBatch::kVertexStride];
            return std::pair(QVector3D(v[0], v[1], v[2]), QVector3D(v[3], v[4], v[5]));
        };
        int inward = 0, counted = 0;
        for (std::size_t t = 0; t + 2 < batch.indices.size(); t += 3) {
            const auto [a, na] = vertex(batch.indices[t]);
            const auto [b, nb] = vertex(batch.indices[t + 1]);
            const auto [c, nc] = vertex(batch.indices[t + 2]);
            const QVector3D n = QVector3D::crossProduct(c - a, b - a);
            if (n.length() < 1e-3f * (b - a).length() * (c - a).length())
                continue; // the poles of a sphere: no area
            ++counted;
            inward += QVector3D::dotProduct(n, na + nb + nc) < 0;
        }
        QVERIFY(counted > 100);
        QCOMPARE(inward, 0);
    }
}

void GlTests::degenerateClips_data()
{
    addSurfaceRows();
}

void GlTests::degenerateClips()
{
    QFETCH(int, kind);
    SkeletonView view { SkeletonView::SurfaceKind(kind) };
    view.resize(320, 240);
    view.setClip(nullptr);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QVERIFY(!grabAfterDraw(view).isNull());
    view.setFrame(10);
    view.setKeyposeFrames({ 0, 5 });
    view.frameSkeleton();
    QVERIFY(!grabAfterDraw(view).isNull());

    const Clip one = makeDemoClip(1.0 / 120.0);
    QCOMPARE(one.motion.frameCount(), 1);
    view.setClip(&one);
    view.setKeyposeFrames({ 0, 3, -1 });
    view.setFrame(5);
    QCOMPARE(view.frame(), 0);
    const QImage image = grabAfterDraw(view);
    QVERIFY(variance(image) > 5.0);

    Clip empty = one;
    empty.motion.values.resize(0, empty.skeleton.channelCount());
    view.setClip(&empty);
    QVERIFY(!grabAfterDraw(view).isNull());
    view.setClip(nullptr);
    QVERIFY(!grabAfterDraw(view).isNull());

    ThumbnailRenderer renderer;
    QCOMPARE(renderer.render(one, 0, {}).size(), QSize(320, 320));
    QCOMPARE(renderer.render(empty, 0, {}).size(), QSize(320, 320));
    QCOMPARE(renderer.render(Clip {}, 0, {}).size(), QSize(320, 320));
}

void GlTests::stripRendersThumbnails()
{
    const Clip demo = makeDemoClip(3.0);
    KeyposeStrip strip;
    strip.resize(300, strip.sizeHint().height());
    strip.setClip(&demo);
    strip.setKeyposes({ 66, 0, 132, 198, 264, 330 });
    QVERIFY(strip.thumbnailsAvailable());
    strip.setCurrentFrame(140);
    strip.show();
    QVERIFY(QTest::qWaitForWindowExposed(&strip));
    // Images arrive from the worker; the cells in view are placeholders until then.
    QTRY_VERIFY_WITH_TIMEOUT(!strip.thumbnail(0).isNull(), 10000);
    QVERIFY(strip.thumbnailsAvailable());
    const QImage shot = strip.grab().toImage();
    QVERIFY(variance(shot) > 20.0);
    // The worker draws from one motion row and the clip's measurements: the same picture as
    // the renderer drawing from the clip (a second path through ThumbnailRenderer).
    bool current = false;
    const QImage fromWorker = strip.thumbnail(66, &current);
    QTRY_VERIFY_WITH_TIMEOUT(!strip.thumbnail(66, &current).isNull() && current, 10000);
    ThumbnailRenderer renderer;
    ThumbnailOptions options;
    options.size = strip.thumbnail(66).size();
    options.background = strip.palette().color(QPalette::Base);
    const QImage direct = renderer.render(demo, 66, options);
    const Difference same = compare(strip.thumbnail(66), direct);
    QVERIFY2(same.fractionDiffering < 0.001, qPrintable(QString::number(same.fractionDiffering)));
    QVERIFY(compare(strip.thumbnail(66), renderer.render(demo, 132, options)).fractionDiffering
        > 0.01);
    Q_UNUSED(fromWorker);
    QSignalSpy clicked(&strip, &KeyposeStrip::frameClicked);
    QTest::mouseClick(&strip, Qt::LeftButton, Qt::NoModifier, QPoint(10, 20));
    QCOMPARE(clicked.count(), 1);
    QCOMPARE(clicked.at(0).at(0).toInt(), 0);
    strip.setClip(nullptr);
    strip.setKeyposes({ 1, 2 });
    strip.grab();
}

// A long clip with thousands of keyposes: only the cells in view (and one view's width either
// side) are rendered, the cache stays within its budget, and scrolling brings new images.
void GlTests::stripRendersOnlyWhatIsInView()
{
    const Clip demo = makeDemoClip(600.0); // 10 minutes at 120 fps
    std::vector<int> keys;
    for (int f = 0; f < demo.motion.frameCount(); f += 30)
        keys.push_back(f); // 2,400 keyposes
    KeyposeStrip strip;
    strip.resize(500, strip.sizeHint().height());
    strip.setClip(&demo);
    strip.setKeyposes(keys);
    strip.show();
    QVERIFY(QTest::qWaitForWindowExposed(&strip));
    const std::vector<int> inView = strip.visibleFrames();
    // 500 px of 90 px cells: 5 or 6 in view (an independent count of the layout's pitch).
    QVERIFY2(inView.size() >= 5 && inView.size() <= 7, qPrintable(QString::number(inView.size())));
    QCOMPARE(inView.front(), 0);
    for (int f : inView)
        QTRY_VERIFY_WITH_TIMEOUT(!strip.thumbnail(f).isNull(), 20000);
    QTest::qWait(1500); // let the worker finish what it was asked for
    // In view plus one view's width either side: a few dozen at most, never thousands.
    const std::vector<int> cached = strip.cachedFrames();
    QVERIFY2(cached.size() <= 3 * inView.size() + 3, qPrintable(QString::number(cached.size())));
    QVERIFY(cached.back() < 30 * int(3 * inView.size() + 3));
    const int rendered = strip.renderedCount();
    QVERIFY(rendered <= int(cached.size()) + 2);

    // Scroll far right: the new cells are drawn, the budget holds (room for ~12 images).
    const qint64 one = strip.cacheBytes() / std::max<qint64>(1, cached.size());
    strip.setCacheBudget(12 * one);
    QVERIFY(strip.cacheBytes() <= 12 * one);
    strip.scrollToFrame(36000);
    const std::vector<int> later = strip.visibleFrames();
    QVERIFY(!later.empty());
    QVERIFY(later.front() >= 35000 && later.front() <= 36000);
    for (int f : later)
        QTRY_VERIFY_WITH_TIMEOUT(!strip.thumbnail(f).isNull(), 20000);
    QTest::qWait(1500);
    QVERIFY2(strip.cacheBytes() <= 12 * one, qPrintable(QString::number(strip.cacheBytes())));
    for (int f : later)
        QVERIFY(!strip.thumbnail(f).isNull()); // what is shown is never what was evicted
    QVERIFY(strip.thumbnail(0).isNull());      // the first screen went (least recently shown)
}

// The images carry the palette's base colour: a dark palette renders them again (the old ones
// stay up meanwhile), and their sides are the strip's device pixel ratio times 84.
void GlTests::stripFollowsThePalette()
{
    const Clip demo = makeDemoClip(3.0);
    KeyposeStrip strip;
    strip.resize(400, strip.sizeHint().height());
    strip.setClip(&demo);
    strip.setKeyposes({ 0, 66, 132 });
    strip.show();
    QVERIFY(QTest::qWaitForWindowExposed(&strip));
    QTRY_VERIFY_WITH_TIMEOUT(!strip.thumbnail(66).isNull(), 10000);
    const QImage light = strip.thumbnail(66);
    QCOMPARE(light.width(), qRound(84 * strip.devicePixelRatioF()));
    QCOMPARE(light.pixelColor(1, 1).rgb(), strip.palette().color(QPalette::Base).rgb());
    QPalette dark = strip.palette();
    const QColor base(30, 32, 40);
    dark.setColor(QPalette::Base, base);
    dark.setColor(QPalette::Window, QColor(20, 20, 24));
    strip.setPalette(dark);
    bool current = true;
    QVERIFY(!strip.thumbnail(66, &current).isNull());
    QVERIFY(!current); // stale until its replacement comes
    QTRY_VERIFY_WITH_TIMEOUT((strip.thumbnail(66, &current), current), 10000);
    const QImage again = strip.thumbnail(66);
    QCOMPARE(again.pixelColor(1, 1).rgb(), base.rgb());
    QVERIFY(compare(light, again).fractionDiffering > 0.5);
}

void GlTests::cachedPlaybackMatchesFullRedraw_data()
{
    addSurfaceRows();
}

// Playback frames drawn over the cached grid/ghost layer (whole copy on the native window,
// the previous pose's rectangle on the widget) are the picture a full redraw of the same frame
// gives, pixel by pixel, at several frames, across a camera move and a keypose change.
void GlTests::cachedPlaybackMatchesFullRedraw()
{
    QFETCH(int, kind);
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    const Clip clip = loadClip(path.toStdString());
    SkeletonView view { SkeletonView::SurfaceKind(kind) };
    view.resize(480, 360);
    view.setClip(&clip);
    view.setKeyposeFrames({ 56, 120, 186, 249 });
    view.setFrame(40);
    QSignalSpy drawn(&view, &SkeletonView::frameDrawn);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QTRY_VERIFY_WITH_TIMEOUT(drawn.count() >= 1, 10000);
    view.probe().setCapture(true);
    int compared = 0;
    double worst = 0;
    const auto playFrames = [&](int from, int to, int step) {
        for (int f = from; f < to; f += step) {
            const int before = drawn.count();
            const SkeletonView::PathCounts was = view.probe().counts();
            view.setFrame(f);
            QTRY_VERIFY_WITH_TIMEOUT(drawn.count() > before, 5000);
            // The antialiased frame at rest, or a fast frame drawn from scratch (the first
            // after a camera or ghost change: ghosts drawn over the live pose, as at rest):
            // not the cached path.
            if (view.probe().capturedWasStill() || view.probe().counts().direct > was.direct)
                continue;
            const QImage shown = view.probe().captured();
            const QImage full = view.probe().renderUncached();
            QVERIFY(!shown.isNull() && !full.isNull());
            const Difference d = compare(shown, full);
            worst = std::max(worst, d.fractionDiffering);
            // Same code, same order, same rasteriser: a handful of pixels at most (5 of the
            // 172,800); a stale layer or a restored rectangle 3 px too small is 16 or more.
            if (d.fractionDiffering > 0.00003 || d.meanAbs > 0.05) {
                if (qEnvironmentVariableIsSet("KEYPOSE_KEEP_RENDERS")) {
                    const QString keep = qEnvironmentVariable("KEYPOSE_KEEP_RENDERS");
                    shown.save(keep + QStringLiteral("/cached_%1.png").arg(f));
                    full.save(keep + QStringLiteral("/full_%1.png").arg(f));
                }
                QFAIL(qPrintable(QStringLiteral("frame %1: %2% of pixels differ, mean %3")
                        .arg(f)
                        .arg(100 * d.fractionDiffering)
                        .arg(d.meanAbs)));
            }
            ++compared;
        }
    };
    playFrames(40, 100, 3);
    view.orbitBy(40.f, 10.f); // a new camera: the layer is rebuilt
    playFrames(100, 160, 3);
    view.setKeyposeFrames({ 56, 186, 249, 300 }); // new ghosts: the layer is rebuilt
    playFrames(160, 220, 3);
    const SkeletonView::PathCounts counts = view.probe().counts();
    qInfo("compared %d frames (worst %.4f%% of pixels): direct %d, built %d, reused %d, "
          "partial %d",
        compared, 100 * worst, counts.direct, counts.layerBuilt, counts.layerReused,
        counts.partialRestores);
    QVERIFY(compared >= 30);
    // The cached path was taken (else this test compares the full redraw with itself).
    QVERIFY(counts.layerBuilt >= 3);
    QVERIFY(counts.layerReused >= 20);
    if (kind == int(SkeletonView::SurfaceKind::Widget))
        QVERIFY(counts.partialRestores >= 20);
}

// Ghosts are the keyposes within ±10 s of the current time (the centre in 2-s steps), at most
// 48; on a short clip every keypose.
void GlTests::ghostsStayNearTheCurrentTime()
{
    const Clip demo = makeDemoClip(120.0);
    const double fps = demo.motion.fps();
    std::vector<int> keys;
    for (int f = 0; f < demo.motion.frameCount(); f += 66)
        keys.push_back(f);
    SkeletonView view;
    view.resize(320, 240);
    view.setClip(&demo);
    view.setKeyposeFrames(keys);
    QCOMPARE(view.ghostWindow(), 10.0);
    for (int frame : { 0, 3000, 7199, 7321, 14000 }) {
        view.setFrame(frame);
        const double centre = std::round(frame / fps / 2.0) * 2.0; // seconds
        std::vector<int> expected;
        for (int k : keys)
            if (std::abs(k / fps - centre) <= 10.0 + 1e-9)
                expected.push_back(k);
        QVERIFY(expected.size() <= 48); // 20 s / 0.55 s: 37 at most
        QCOMPARE(view.ghostFrames(), expected);
    }
    view.setGhostWindow(0);
    QCOMPARE(view.ghostFrames(), keys);
    view.setGhostWindow(10);
    // A denser clip: the 48 nearest the window's centre.
    std::vector<int> dense;
    for (int f = 0; f < demo.motion.frameCount(); f += 12)
        dense.push_back(f);
    view.setKeyposeFrames(dense);
    view.setFrame(6000); // 50 s: centre 50 s = frame 6000
    const std::vector<int> g = view.ghostFrames();
    QCOMPARE(int(g.size()), 48);
    QCOMPARE(g.front(), 6000 - 24 * 12);
    QCOMPARE(g.back(), 6000 + 23 * 12);
    view.setGhostsVisible(false);
    QVERIFY(view.ghostFrames().empty());
    // The 3-D view shows the ghosts of a short clip as before: all of them.
    const Clip shortClip = makeDemoClip(6.0);
    view.setGhostsVisible(true);
    view.setClip(&shortClip);
    view.setKeyposeFrames({ 66, 132, 198, 264, 330, 396, 462, 528, 594, 660 });
    view.setFrame(700);
    QCOMPARE(int(view.ghostFrames().size()), 10);
}

void GlTests::thumbnailsCommand()
{
#ifdef KEYPOSE_HAVE_THUMBNAILS_CMD
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    QTemporaryDir dir;
    const int rc = runThumbnailsCommand(
        path.toStdString(), dir.path().toStdString(), 128, 128, true, LoadOptions {}, Params {});
    QCOMPARE(rc, 0);
    const QStringList pngs = QDir(dir.path()).entryList({ "07_01_*.png" });
    QVERIFY2(pngs.size() >= 2, qPrintable(pngs.join(',')));
    QVERIFY(QFileInfo::exists(dir.filePath("sheet.png")));
    // The user's saved edits are applied: a copy of the clip (in a temporary folder) with a
    // sidecar that adds frame 30 and removes the first automatic keypose.
    const QString copy = dir.filePath("edited/07_01.bvh");
    QVERIFY(QDir().mkpath(dir.filePath("edited")));
    QVERIFY(QFile::copy(path, copy));
    const QString firstAuto = pngs.first();  // "07_01_NNN.png", time order
    const int firstFrame = firstAuto.mid(6, 3).toInt();
    KeyposeEdits edits;
    edits.overrides[30] = true;
    edits.overrides[firstFrame] = false;
    saveEdits(sidecarPath(copy.toStdString()), "07_01.bvh", edits);
    const QString editedOut = dir.filePath("edited-out");
    QCOMPARE(runThumbnailsCommand(copy.toStdString(), editedOut.toStdString(), 96, 96, false,
                 LoadOptions {}, Params {}),
        0);
    QVERIFY(QFileInfo::exists(editedOut + "/07_01_030.png"));
    QVERIFY(!QFileInfo::exists(editedOut + "/" + firstAuto));
    QCOMPARE(QDir(editedOut).entryList({ "07_01_*.png" }).size(), pngs.size());
    QVERIFY(runThumbnailsCommand(dir.filePath("missing.bvh").toStdString(),
                dir.path().toStdString(), 128, 128, false, LoadOptions {}, Params {})
        != 0);
#else
    QSKIP("keypose_thumbnails_cmd not built");
#endif
}

#ifdef KEYPOSE_CLI_PATH
namespace {

// `keypose-cli thumbnails CLIP --out OUT --size 160x160` in a child process; `display`: keep
// this process's (Xvfb) display, else the child gets no DISPLAY / WAYLAND_DISPLAY / XAUTHORITY /
// QT_QPA_PLATFORM and must find the headless route by itself. The images by file name.
QMap<QString, QImage> cliThumbnails(const QString& clip, const QString& out, bool display)
{
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    if (!display)
        for (const char* name : { "DISPLAY", "WAYLAND_DISPLAY", "XAUTHORITY", "QT_QPA_PLATFORM" })
            env.remove(QString::fromLatin1(name));
    QProcess cli;
    cli.setProcessEnvironment(env);
    cli.start(QStringLiteral(KEYPOSE_CLI_PATH),
        { "thumbnails", clip, "--out", out, "--size", "160x160" });
    QMap<QString, QImage> images;
    if (!cli.waitForFinished(120000) || cli.exitStatus() != QProcess::NormalExit
        || cli.exitCode() != 0) {
        qWarning("keypose-cli (%s): %s", display ? "X" : "no display",
            cli.readAllStandardError().constData());
        cli.kill();
        cli.waitForFinished(5000);
        return images;
    }
    for (const QString& f : QDir(out).entryList({ "*.png" }))
        images.insert(f, QImage(QDir(out).filePath(f)));
    return images;
}

// `image` moved right by `dx` pixels, the uncovered band filled with its first column.
QImage shifted(const QImage& image, int dx)
{
    QImage moved = image.convertToFormat(QImage::Format_ARGB32);
    for (int y = 0; y < moved.height(); ++y)
        for (int x = moved.width() - 1; x >= 0; --x)
            moved.setPixel(x, y, image.pixel(std::max(0, x - dx), y));
    return moved;
}

} // namespace
#endif

// The same thumbnails with no display (EGL, surfaceless) as under X: keypose-cli renders
// 07_01's keyposes both ways and every pair agrees within the antialiasing noise. Noise measured
// first on this machine (Mesa 22.3 llvmpipe, 160 px, 4x MSAA): two X renders are bit-identical,
// and so is X against headless (mean 0, max 0), while the same picture moved by one pixel
// differs by a mean of 2.8-3.0 with 4.1% of its pixels off by more than 24, and a missing
// skeleton by 6%. Bound: mean <= 0.5 and <= 0.5% of pixels, a sixth of a one-pixel shift, so a
// rasteriser that rounds an edge differently passes and a moved or missing pose does not.
void GlTests::headlessThumbnailsMatchX()
{
#ifdef KEYPOSE_CLI_PATH
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    QTemporaryDir dir;
    const QMap<QString, QImage> x = cliThumbnails(path, dir.filePath("x"), true);
    const QMap<QString, QImage> headless = cliThumbnails(path, dir.filePath("headless"), false);
    QVERIFY2(x.size() >= 2, "keypose-cli under X wrote no thumbnails");
    QCOMPARE(headless.keys(), x.keys());
    constexpr double kMeanBound = 0.5, kFractionBound = 0.005;
    for (auto it = x.cbegin(); it != x.cend(); ++it) {
        const QImage& a = it.value();
        const QImage& b = headless.value(it.key());
        QCOMPARE(b.size(), QSize(160, 160));
        const Difference d = compare(a, b);
        QVERIFY2(d.meanAbs <= kMeanBound && d.fractionDiffering <= kFractionBound,
            qPrintable(QStringLiteral("%1: mean %2, %3 of pixels differ")
                           .arg(it.key()).arg(d.meanAbs).arg(d.fractionDiffering)));
        // The bound tells pictures apart: the pose moved by one pixel, or not drawn at all.
        const Difference moved = compare(a, shifted(a, 1));
        QVERIFY2(moved.meanAbs > kMeanBound || moved.fractionDiffering > kFractionBound,
            qPrintable(QStringLiteral("%1: a 1 px shift is within the bound").arg(it.key())));
        QImage blank(a.size(), QImage::Format_ARGB32);
        blank.fill(ThumbnailOptions {}.background);
        const Difference empty = compare(a, blank);
        QVERIFY2(empty.fractionDiffering > kFractionBound,
            qPrintable(QStringLiteral("%1: no figure on the picture").arg(it.key())));
    }
#else
    QSKIP("keypose-cli not built");
#endif
}

// `keypose_gl_tests --update-references`: writes the reference image and runs no test (what
// script/update-references calls). The only place that writes it.
int updateReferences()
{
    const QString path = QDir(keypose::test::mocapDir()).filePath("bvh/07_01.bvh");
    if (!QFileInfo::exists(path)) {
        std::fprintf(stderr, "update-references: missing %s\n", qPrintable(path));
        return 1;
    }
    const QImage image = renderReferencePicture(loadClip(path.toStdString()));
    if (image.isNull() || !image.save(referencePath())) {
        std::fprintf(stderr, "update-references: cannot write %s\n", qPrintable(referencePath()));
        return 1;
    }
    std::printf("wrote %s\n", qPrintable(referencePath()));
    return 0;
}

int main(int argc, char** argv)
{
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    if (argc == 2 && QByteArray(argv[1]) == "--update-references")
        return updateReferences();
    GlTests tests;
    return QTest::qExec(&tests, argc, argv);
}

#include "test_render.moc"
