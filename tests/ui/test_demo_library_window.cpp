// The demo library on a first run (issue 21), under Xvfb: with an empty per-user folder the app
// opens the generated demo library, indexed in the background and shown as tiles with the demo
// banner; a second start reopens the last library; --demo opens the demo library on demand.
// Both through the functions main_gui.cpp calls (startupLibrary, prepareDemoLibrary) in this
// process, and through the real `keypose` binary with HOME and the XDG folders in a temp dir.
#include "core/evaluation/truth.h"
#include "core/library/library.h"
#include "tests/qt_test_support.h"
#include "ui/library/demo_banner.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QApplication>
#include <QDirIterator>
#include <QFile>
#include <QImage>
#include <QProcess>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QToolBar>
#include <QtTest>

using namespace keypose::ui;

namespace {

bool waitFor(QSignalSpy& spy, int ms)
{
    return spy.count() > 0 || spy.wait(ms);
}

int clipFiles(const QString& dir)
{
    int n = 0;
    QDirIterator it(dir, { QStringLiteral("*.bvh"), QStringLiteral("*.amc") }, QDir::Files);
    while (it.hasNext()) {
        it.next();
        ++n;
    }
    return n;
}

QToolBar* bannerBar(LibraryWindow& w)
{
    return w.findChild<QToolBar*>(QStringLiteral("demoBannerBar"));
}

} // namespace

class TestDemoLibraryWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void firstRunOpensTheDemoLibraryWithTilesAndBanner();
    void secondStartReopensTheLastLibrary();
    void demoOptionOpensTheDemoLibrary();
    void theAppsFirstRunSecondRunAndDemoOption();

private:
    bool openAndIndex(LibraryWindow& w, const QString& dir);
    QTemporaryDir m_other; // a library of one's own: one real clip
};

void TestDemoLibraryWindow::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", walk);
    QStandardPaths::setTestModeEnabled(true); // per-user folders under ~/.qttest
    QDir(demoLibraryDir()).removeRecursively();
    QSettings().remove(QStringLiteral("library/recent"));
    QVERIFY(m_other.isValid());
    QVERIFY(QFile::copy(walk, m_other.filePath(QStringLiteral("07_01.bvh"))));
}

bool TestDemoLibraryWindow::openAndIndex(LibraryWindow& w, const QString& dir)
{
    QSignalSpy opened(&w, &LibraryWindow::libraryOpened);
    QSignalSpy indexed(&w, &LibraryWindow::indexingFinished);
    w.openLibrary(dir);
    return waitFor(opened, 30000) && waitFor(indexed, 120000);
}

void TestDemoLibraryWindow::firstRunOpensTheDemoLibraryWithTilesAndBanner()
{
    // Nothing remembered, no demo folder yet: the start opens the demo library, written now.
    QVERIFY(LibraryWindow::recentLibraries().isEmpty());
    QVERIFY(!QFileInfo::exists(demoLibraryDir()));
    QString error;
    const QString dir = startupLibrary(&error);
    QVERIFY2(error.isEmpty(), qPrintable(error));
    QCOMPARE(dir, demoLibraryDir());
    const int files = clipFiles(dir);
    QVERIFY(files >= 20);

    LibraryWindow w;
    w.setInteractive(false);
    w.resize(1280, 820);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openAndIndex(w, dir));
    // Every clip a tile, analysed, none with a problem.
    QVERIFY(w.isGridMode());
    QCOMPARE(w.model()->rowCount(), files);
    QCOMPARE(w.filterModel()->rowCount(), files);
    for (const keypose::library::ClipRow& c : w.model()->clips()) {
        QVERIFY2(c.problem.empty(), c.problem.c_str());
        QVERIFY(c.analysed);
        QVERIFY(!c.keyposes.empty());
    }
    QVERIFY(!w.grid()->visibleRows().empty());
    // The generator's truth is the library's truth: each clip's, read back from library.db,
    // is its truth file's.
    for (const keypose::library::ClipRow& c : w.model()->clips()) {
        const auto stored = w.library()->truth(c.id);
        QVERIFY2(stored, c.relPath.c_str());
        const keypose::GroundTruth file
            = keypose::loadTruth(keypose::truthPathFor(w.library()->absolutePath(c)));
        QCOMPARE(stored->frames, file.frames);
    }
    // The banner: shown, saying it is a demo and how to open one's own folder.
    QToolBar* bar = bannerBar(w);
    QVERIFY(bar);
    QVERIFY(bar->isVisible());
    auto* banner = bar->findChild<DemoBanner*>();
    QVERIFY(banner);
    const QString text = banner->text();
    QVERIFY(text.contains(QStringLiteral("Demo library")));
    QVERIFY(text.contains(QStringLiteral("Open Folder")));
    QVERIFY(text.contains(QStringLiteral("drag a folder")));
    QVERIFY(text.contains(QStringLiteral("keypose DIR")));
    // Slim: one line of text, well under a tenth of the window.
    QVERIFY(bar->height() < w.height() / 10);
    // …and never wider than the window's own narrowest layout, so it cannot widen the window.
    QVERIFY(bar->minimumSizeHint().width() <= w.centralWidget()->minimumSizeHint().width());
    QCOMPARE(LibraryWindow::recentLibraries().value(0), dir);
}

void TestDemoLibraryWindow::secondStartReopensTheLastLibrary()
{
    // The demo library was the last one: reopened as it is, not rewritten.
    const QString readme = QDir(demoLibraryDir()).filePath(QStringLiteral("README.txt"));
    const QDateTime written = QFileInfo(readme).lastModified();
    QCOMPARE(startupLibrary(), demoLibraryDir());
    QCOMPARE(QFileInfo(readme).lastModified(), written);

    // A folder of one's own opened in the demo window: no banner there, and the next start
    // reopens that folder.
    LibraryWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openAndIndex(w, demoLibraryDir()));
    QVERIFY(bannerBar(w)->isVisible());
    QVERIFY(openAndIndex(w, m_other.path()));
    QVERIFY(!bannerBar(w)->isVisible());
    QCOMPARE(w.model()->rowCount(), 1);
    QCOMPARE(startupLibrary(), m_other.path());
    // Its folder gone: the demo library again.
    QSettings().setValue(
        QStringLiteral("library/recent"), QStringList { m_other.filePath(QStringLiteral("gone")) });
    QCOMPARE(startupLibrary(), demoLibraryDir());
    QSettings().setValue(QStringLiteral("library/recent"), QStringList { m_other.path() });
}

void TestDemoLibraryWindow::demoOptionOpensTheDemoLibrary()
{
    // --demo: the demo library whatever was open last, rewritten when a file is missing.
    QCOMPARE(LibraryWindow::recentLibraries().value(0), m_other.path());
    QVERIFY(QFile::remove(QDir(demoLibraryDir()).filePath(QStringLiteral("wave.bvh"))));
    QString error;
    QCOMPARE(prepareDemoLibrary(&error), demoLibraryDir());
    QVERIFY(error.isEmpty());
    QVERIFY(QFileInfo::exists(QDir(demoLibraryDir()).filePath(QStringLiteral("wave.bvh"))));
    // File ▸ Open Demo Library in a window holding one's own folder.
    LibraryWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openAndIndex(w, m_other.path()));
    QVERIFY(!bannerBar(w)->isVisible());
    auto* action = w.findChild<QAction*>(QStringLiteral("actionOpenDemoLibrary"));
    QVERIFY(action);
    QSignalSpy opened(&w, &LibraryWindow::libraryOpened);
    action->trigger();
    QVERIFY(waitFor(opened, 30000));
    QCOMPARE(w.root(), demoLibraryDir());
    QVERIFY(bannerBar(w)->isVisible());
}

// The real app with a fresh HOME: the first run writes and shows the demo library; a second run
// reopens the last library (here one of one's own, so no demo folder is written); --demo writes
// and opens the demo library. Each run grabs the window once indexed and drawn.
void TestDemoLibraryWindow::theAppsFirstRunSecondRunAndDemoOption()
{
    QTemporaryDir home;
    QVERIFY(home.isValid());
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("HOME"), home.path());
    env.insert(QStringLiteral("XDG_DATA_HOME"), home.filePath(QStringLiteral("data")));
    env.insert(QStringLiteral("XDG_CONFIG_HOME"), home.filePath(QStringLiteral("config")));
    const QString demoDir = home.filePath(QStringLiteral("data/Keypose/keypose/demo-library"));
    const QString conf = home.filePath(QStringLiteral("config/Keypose/keypose.conf"));
    auto run = [&](const QStringList& extra, const QString& shot) {
        QProcess app;
        app.setProcessEnvironment(env);
        app.start(QStringLiteral(KEYPOSE_APP),
            QStringList { QStringLiteral("--size"), QStringLiteral("1100x700"),
                QStringLiteral("--screenshot"), shot }
                + extra);
        if (!app.waitForFinished(120000)) {
            app.kill();
            app.waitForFinished();
            return false;
        }
        if (app.exitCode() != 0)
            qWarning() << app.readAllStandardError();
        return app.exitCode() == 0 && !QImage(shot).isNull();
    };
    const QString first = home.filePath(QStringLiteral("first.png"));
    QVERIFY(run({}, first));
    QVERIFY(clipFiles(demoDir) >= 20);
    const QSettings afterFirst(conf, QSettings::IniFormat);
    QCOMPARE(afterFirst.value(QStringLiteral("library/recent")).toStringList().value(0), demoDir);

    // Second run with one's own folder remembered last and no demo folder: it opens that folder
    // and writes no demo library.
    QVERIFY(QDir(demoDir).removeRecursively());
    {
        QSettings s(conf, QSettings::IniFormat);
        s.setValue(QStringLiteral("library/recent"), QStringList { m_other.path() });
    }
    QVERIFY(run({}, home.filePath(QStringLiteral("second.png"))));
    QVERIFY(!QFileInfo::exists(demoDir));
    QCOMPARE(QSettings(conf, QSettings::IniFormat)
                 .value(QStringLiteral("library/recent"))
                 .toStringList()
                 .value(0),
        m_other.path());

    // --demo: the demo library, written and opened (now the last library).
    QVERIFY(run({ QStringLiteral("--demo") }, home.filePath(QStringLiteral("demo.png"))));
    QVERIFY(clipFiles(demoDir) >= 20);
    QCOMPARE(QSettings(conf, QSettings::IniFormat)
                 .value(QStringLiteral("library/recent"))
                 .toStringList()
                 .value(0),
        demoDir);
}

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("KeyposeTest"));
    QApplication::setApplicationName(QStringLiteral("keypose-demo-library-test"));
    TestDemoLibraryWindow test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_demo_library_window.moc"
