// Clips out as BVH from the windows (issue 16; docs/formats.md "Export"): the clip window's File ▸
// Export ▸ Clip as BVH… / Keyposes as Keyframes… on a temporary copy of 07_01 with a sidecar
// edit — the written file read back by our reader, its frames at the keyposes the window shows
// (the edit applied) equal to the original's within 1e-4 body heights; a range; Cancel (the
// worker held back deterministically) writes nothing; a failed write says so and keeps the old
// file. The library window's Selection ▸ Export … as BVH / as Keyframes for two clips (BVH and
// ASF/AMC), and a folder inside the library refused. GL (Xvfb), label "gl".
#include "core/formats/bvh.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/edits.h"
#include "core/kinematics/forward_kinematics.h"
#include "tests/qt_test_support.h"
#include "ui/library/batch_actions.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/dialogs/bvh_export_dialog.h"
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/session/bvh_export.h"

#include <QAction>
#include <QFile>
#include <QLineEdit>
#include <QMenu>
#include <QPainter>
#include <QMenuBar>
#include <QMessageBox>
#include <QSemaphore>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QThreadPool>
#include <QToolButton>
#include <QStatusBar>
#include <QtConcurrent/QtConcurrentRun>
#include <QtTest>

using namespace keypose;
using namespace keypose::ui;

namespace {

std::string readAll(const QString& path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return f.readAll().toStdString();
}

// Largest joint distance between frame `fa` of `a` and frame `fb` of `b`, joints by name.
double maxDistance(const Clip& a, int fa, const Clip& b, int fb)
{
    const Pose pa = poseAt(a, fa), pb = poseAt(b, fb);
    double worst = 0.0;
    for (int j = 0; j < a.skeleton.jointCount(); ++j) {
        const int k = b.skeleton.find(a.skeleton.names[j]);
        if (k < 0)
            return HUGE_VAL;
        worst = std::max(worst, (pa.positions[j] - pb.positions[k]).norm());
    }
    return worst;
}

QAction* findAction(QWidget* w, const char* name)
{
    return w->findChild<QAction*>(QLatin1String(name));
}

} // namespace

class TestBvhExport : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void clipWindowExportsKeyframesWithTheEdits();
    void clipWindowExportsARange();
    void cancelWritesNothing();
    void aFailedWriteSaysSoAndKeepsTheOldFile();
    void libraryExportsTheSelectionAsBvhAndKeyframes();
    void screenshotsOfTheMenuAndDialog();

private:
    bool waitExport(QSignalSpy& spy) { return QTest::qWaitFor([&] { return !spy.isEmpty(); }, 60000); }

    QTemporaryDir m_dir;
    QString m_clip;
    std::unique_ptr<MainWindow> m_window;
};

void TestBvhExport::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", probe);
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(m_dir.isValid());
    qputenv("XDG_DATA_HOME", m_dir.filePath(QStringLiteral("data")).toLocal8Bit());
    m_clip = m_dir.filePath(QStringLiteral("07_01.bvh"));
    QVERIFY(QFile::copy(
        QDir(keypose::test::mocapDir()).filePath(QStringLiteral("bvh/07_01.bvh")), m_clip));
    m_window = std::make_unique<MainWindow>();
    m_window->show();
    QVERIFY(QTest::qWaitForWindowExposed(m_window.get()));
    m_window->openClip(m_clip);
    QVERIFY(QTest::qWaitFor(
        [&] { return m_window->clipDocument()->document()->analysis() != nullptr; }, 60000));
}

void TestBvhExport::clipWindowExportsKeyframesWithTheEdits()
{
    KeyposeDocument* doc = m_window->clipDocument()->document();
    const std::vector<int> automatic = doc->keyposes();
    QVERIFY(automatic.size() >= 3);
    // The user's edit: a keypose added between the first two.
    const int added = (automatic[0] + automatic[1]) / 2;
    KeyposeEdits edits = doc->edits();
    setKeypose(edits, automatic, added, true);
    doc->setEdits(edits);
    const std::vector<int> shown = doc->keyposes();
    QCOMPARE(shown.size(), automatic.size() + 1);

    QMenu* menu = m_window->menuBar()->findChild<QMenu*>(QStringLiteral("exportBvhMenu"));
    QVERIFY(menu);
    QAction* clipAction = findAction(m_window.get(), "actionExportClipBvh");
    QAction* keyAction = findAction(m_window.get(), "actionExportKeyframes");
    QVERIFY(clipAction && keyAction);
    QVERIFY(clipAction->isEnabled() && keyAction->isEnabled());
    QCOMPARE(keyAction->text(), QStringLiteral("Keyposes as &Keyframes…"));

    BvhExportMenu* bvh = m_window->clipShell()->bvhExport();
    QSignalSpy done(bvh->exporter(), &BvhExporter::finished);
    const QString out = m_dir.filePath(QStringLiteral("keyframes.bvh"));
    ExportOptions o;
    o.motion = ExportMotion::Keyframes;
    o.keyposes = shown;
    QVERIFY(bvh->startExport(out, o));
    QVERIFY(!keyAction->isEnabled()); // one at a time
    QVERIFY(waitExport(done));
    QCOMPARE(done.first().at(1).toString(), QString());
    QVERIFY(keyAction->isEnabled());

    const Clip original = loadClip(m_clip.toStdString());
    const Clip back = parseBvh(readAll(out), "keyframes.bvh");
    QCOMPARE(back.motion.frameCount(), original.motion.frameCount());
    const double tol = 1e-4 * doc->analysis()->bodyHeight;
    for (int k : shown)
        QVERIFY2(maxDistance(original, k, back, k) < tol, qPrintable(QString::number(k)));
    // Between the added keypose and the next one the frames are rebuilt, not the file's.
    const int mid = (added + automatic[1]) / 2;
    QVERIFY(maxDistance(original, mid, back, mid) > tol);
}

void TestBvhExport::clipWindowExportsARange()
{
    BvhExportMenu* bvh = m_window->clipShell()->bvhExport();
    QSignalSpy done(bvh->exporter(), &BvhExporter::finished);
    const QString out = m_dir.filePath(QStringLiteral("range.bvh"));
    ExportOptions o;
    o.first = 40;
    o.last = 140;
    QVERIFY(bvh->startExport(out, o));
    QVERIFY(waitExport(done));
    QCOMPARE(done.first().at(1).toString(), QString());
    const Clip original = loadClip(m_clip.toStdString());
    const Clip back = parseBvh(readAll(out), "range.bvh");
    QCOMPARE(back.motion.frameCount(), 101);
    const double tol = 1e-4 * m_window->clipDocument()->document()->analysis()->bodyHeight;
    for (int f : { 0, 50, 100 })
        QVERIFY(maxDistance(original, 40 + f, back, f) < tol);
    QVERIFY(m_window->statusBar()->currentMessage().contains(QStringLiteral("range.bvh")));
}

void TestBvhExport::cancelWritesNothing()
{
    // Every pool thread held, so the export waits in the queue; cancelled before it runs: the
    // worker sees it at its first progress report (frame 0) and writes nothing.
    QThreadPool* pool = QThreadPool::globalInstance();
    QSemaphore release;
    QSemaphore holding;
    const int threads = pool->maxThreadCount();
    for (int i = 0; i < threads; ++i)
        pool->start([&] {
            holding.release();
            release.acquire();
        });
    holding.acquire(threads);
    BvhExportMenu* bvh = m_window->clipShell()->bvhExport();
    QSignalSpy done(bvh->exporter(), &BvhExporter::finished);
    const QString out = m_dir.filePath(QStringLiteral("cancelled.bvh"));
    QVERIFY(bvh->startExport(out, ExportOptions {}));
    QToolButton* button = m_window->findChild<QToolButton*>(QStringLiteral("cancelBvhExport"));
    QVERIFY(button && button->isVisible());
    button->click();
    release.release(threads);
    QVERIFY(waitExport(done));
    QVERIFY(done.first().at(2).toBool());
    QVERIFY(!QFile::exists(out));
    QVERIFY(!button->isVisible());
    QVERIFY(m_window->statusBar()->currentMessage().contains(QStringLiteral("cancelled")));
}

void TestBvhExport::aFailedWriteSaysSoAndKeepsTheOldFile()
{
    BvhExportMenu* bvh = m_window->clipShell()->bvhExport();
    QSignalSpy done(bvh->exporter(), &BvhExporter::finished);
    // The clip's own file: refused, the clip untouched, a non-modal notice.
    const std::string before = readAll(m_clip);
    QVERIFY(bvh->startExport(m_clip, ExportOptions {}));
    QVERIFY(waitExport(done));
    QVERIFY(done.first().at(1).toString().contains(QStringLiteral("input")));
    QCOMPARE(readAll(m_clip), before);
    QVERIFY(bvh->notice() && bvh->notice()->isVisible() && !bvh->notice()->isModal());
    bvh->notice()->close();
    // A folder that does not exist: could not write, said.
    done.clear();
    QVERIFY(bvh->startExport(m_dir.filePath(QStringLiteral("no/such/x.bvh")), ExportOptions {}));
    QVERIFY(waitExport(done));
    QVERIFY(done.first().at(1).toString().contains(QStringLiteral("could not write")));
    QVERIFY(m_window->statusBar()->currentMessage().contains(QStringLiteral("failed")));
    if (bvh->notice())
        bvh->notice()->close();
}

void TestBvhExport::libraryExportsTheSelectionAsBvhAndKeyframes()
{
    KEYPOSE_QREQUIRE_MOCAP("asf-amc/07_05.amc", amc);
    const QString root = m_dir.filePath(QStringLiteral("lib"));
    const QDir mocap(keypose::test::mocapDir());
    QDir().mkpath(root + "/asf-amc");
    QVERIFY(QFile::copy(mocap.filePath("bvh/07_01.bvh"), root + "/07_01.bvh"));
    QVERIFY(QFile::copy(mocap.filePath("asf-amc/07_05.amc"), root + "/asf-amc/07_05.amc"));
    QVERIFY(QFile::copy(mocap.filePath("asf-amc/07.asf"), root + "/asf-amc/07.asf"));
    LibraryWindow window;
    window.setInteractive(false);
    window.resize(1200, 800);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QSignalSpy opened(&window, &LibraryWindow::libraryOpened);
    QSignalSpy indexed(&window, &LibraryWindow::indexingFinished);
    window.openLibrary(root);
    QVERIFY(QTest::qWaitFor([&] { return !opened.isEmpty(); }, 30000));
    QVERIFY(QTest::qWaitFor([&] { return !indexed.isEmpty(); }, 120000));
    QCOMPARE(window.model()->rowCount(), 2);
    std::vector<qint64> ids;
    for (const library::ClipRow& r : window.model()->clips())
        ids.push_back(r.id);
    QVERIFY(findAction(&window, "actionBatchBvh"));
    QVERIFY(findAction(&window, "actionBatchKeyframes"));

    BatchRunner* runner = window.findChild<BatchRunner*>();
    QVERIFY(runner);
    const QString out = m_dir.filePath(QStringLiteral("exported"));
    for (BatchKind kind : { BatchKind::Bvh, BatchKind::Keyframes }) {
        QSignalSpy finished(runner, &BatchRunner::finished);
        QVERIFY(window.startBatch(kind, out, ids));
        QVERIFY(QTest::qWaitFor([&] { return !finished.isEmpty(); }, 60000));
        const BatchReport& r = runner->lastReport();
        QVERIFY2(r.failures.isEmpty() && r.error.isEmpty(), qPrintable(r.summary()));
        QCOMPARE(r.written.size(), 2);
        for (const library::ClipRow& row : window.model()->clips()) {
            const QString file = batchOutputBase(out, row.relPath)
                + (kind == BatchKind::Keyframes ? "_keyframes.bvh" : ".bvh");
            QVERIFY2(r.written.contains(file), qPrintable(file));
            const Clip original = loadClip((root + "/" + QString::fromStdString(row.relPath))
                                               .toStdString());
            const Clip back = parseBvh(readAll(file), file.toStdString());
            QCOMPARE(back.motion.frameCount(), original.motion.frameCount());
            // Tolerance: 1e-4 of a rough body height (the rest pose's vertical extent).
            const Pose rest = restPose(original.skeleton);
            double lo = HUGE_VAL, hi = -HUGE_VAL;
            for (const Eigen::Vector3d& p : rest.positions) {
                lo = std::min(lo, p.y());
                hi = std::max(hi, p.y());
            }
            const double tol = 1e-4 * (hi - lo);
            QVERIFY(!row.keyposes.empty());
            for (int k : row.keyposes)
                QVERIFY2(maxDistance(original, k, back, k) < tol,
                    qPrintable(QStringLiteral("%1 frame %2").arg(file).arg(k)));
        }
    }
    // A folder inside the library is refused before anything is written.
    QSignalSpy finished(runner, &BatchRunner::finished);
    QVERIFY(window.startBatch(BatchKind::Bvh, root + "/out", ids));
    QVERIFY(QTest::qWaitFor([&] { return !finished.isEmpty(); }, 30000));
    QVERIFY(runner->lastReport().error.contains(QStringLiteral("outside the library")));
    QVERIFY(!QDir(root + "/out").exists());
}

// KEYPOSE_BVH_SCREENSHOT=DIR: DIR/bvh_export_menu.png (File ▸ Export open) and
// DIR/bvh_export_dialog.png (Keyposes as Keyframes…), to look at.
void TestBvhExport::screenshotsOfTheMenuAndDialog()
{
    const QString dir = qEnvironmentVariable("KEYPOSE_BVH_SCREENSHOT");
    if (dir.isEmpty())
        QSKIP("KEYPOSE_BVH_SCREENSHOT not set");
    QMenu* file = m_window->menuBar()->findChild<QMenu*>();
    for (QMenu* m : m_window->menuBar()->findChildren<QMenu*>())
        if (m->title() == QStringLiteral("&File"))
            file = m;
    QMenu* sub = m_window->menuBar()->findChild<QMenu*>(QStringLiteral("exportBvhMenu"));
    QVERIFY(file && sub);
    file->popup(m_window->mapToGlobal(QPoint(10, 30)));
    QTest::qWait(200);
    sub->popup(file->mapToGlobal(QPoint(file->width(), file->actionGeometry(sub->menuAction()).top())));
    QTest::qWait(300);
    QImage shot(file->width() + sub->width() + 10, std::max(file->height(), sub->height() + 200),
        QImage::Format_ARGB32);
    shot.fill(Qt::white);
    {
        QPainter p(&shot);
        p.drawPixmap(0, 0, file->grab());
        p.drawPixmap(file->width() + 10, file->actionGeometry(sub->menuAction()).top(), sub->grab());
    }
    QVERIFY(shot.save(dir + "/bvh_export_menu.png"));
    sub->hide();
    file->hide();
    BvhExportRequest r;
    r.path = m_dir.filePath(QStringLiteral("07_01_keyframes.bvh"));
    r.last = m_window->clipDocument()->document()->clip()->motion.frameCount() - 1;
    r.keyframes = true;
    BvhExportDialog dialog(r, m_window->clipDocument()->document()->clip()->motion.frameCount(),
        int(m_window->clipDocument()->document()->keyposes().size()), m_clip, m_window.get());
    dialog.show();
    QVERIFY(QTest::qWaitForWindowExposed(&dialog));
    QTest::qWait(200);
    QVERIFY(dialog.grab().save(dir + "/bvh_export_dialog.png"));
    dialog.findChild<QLineEdit*>(QStringLiteral("bvhPath"))->setText(m_clip);
    QTest::qWait(100);
    QVERIFY(dialog.grab().save(dir + "/bvh_export_dialog_refused.png"));
}

QTEST_MAIN(TestBvhExport)
#include "test_bvh_export.moc"
