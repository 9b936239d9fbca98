// The library window while another writer (a second connection, as a script or another window
// would be) changes the same library (issue 14): outside edits and ground-truth marks are merged
// into the open clip's document without losing the window's own, the window's next save does
// not erase them (it stores only the frames it changed), undo undoes the window's own changes
// frame by frame, and tiles of other clips follow. On a temporary copy of two real clips; needs
// a GL context (Xvfb), label "gl".
#include "tests/qt_test_support.h"
#include "ui/commands/keypose_commands.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_view.h"
#include "ui/session/annotation_store.h"
#include "ui/session/playback_controller.h"

#include <QDirIterator>
#include <QElapsedTimer>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>

using namespace keypose;
using namespace keypose::ui;

namespace {

bool waitFor(QSignalSpy& spy, int ms)
{
    return QTest::qWaitFor([&] { return !spy.isEmpty(); }, ms);
}

bool has(const std::vector<int>& v, int f)
{
    return std::find(v.begin(), v.end(), f) != v.end();
}

} // namespace

class TestLibraryOutside : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void outsideEditsMergedAndKept();
    void outsideTruthMergedAndKept();
    void otherClipsTilesFollow();
    void windowAndScriptsSoak();

private:
    bool openClip(LibraryWindow& w, qint64 id);
    qint64 idOf(const library::Library& lib, const char* name) const;

    QTemporaryDir m_dir;
    QString m_root;
    std::unique_ptr<LibraryWindow> m_window;
};

void TestLibraryOutside::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", first);
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(m_dir.isValid());
    m_root = m_dir.filePath(QStringLiteral("lib"));
    QVERIFY(QDir().mkpath(m_root));
    QVERIFY(QFile::copy(first, m_root + QStringLiteral("/07_01.bvh")));
    QVERIFY(QFile::copy(second, m_root + QStringLiteral("/07_02.bvh")));

    m_window = std::make_unique<LibraryWindow>();
    m_window->setInteractive(false);
    m_window->resize(1400, 900);
    m_window->show();
    QVERIFY(QTest::qWaitForWindowExposed(m_window.get()));
    QSignalSpy opened(m_window.get(), &LibraryWindow::libraryOpened);
    QSignalSpy indexed(m_window.get(), &LibraryWindow::indexingFinished);
    m_window->openLibrary(m_root);
    QVERIFY(waitFor(opened, 30000));
    QVERIFY(waitFor(indexed, 120000));
    QCOMPARE(m_window->model()->rowCount(), 2);
}

qint64 TestLibraryOutside::idOf(const library::Library& lib, const char* name) const
{
    for (const library::ClipRow& r : lib.clips())
        if (r.relPath == name)
            return r.id;
    return -1;
}

bool TestLibraryOutside::openClip(LibraryWindow& w, qint64 id)
{
    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    w.openClip(id);
    return waitFor(clipOpened, 60000);
}

void TestLibraryOutside::outsideEditsMergedAndKept()
{
    LibraryWindow& w = *m_window;
    const qint64 id = idOf(*w.library(), "07_01.bvh");
    QVERIFY(id > 0);
    QVERIFY(openClip(w, id));
    KeyposeDocument* doc = w.clipDocument()->document();
    const std::vector<int> automatic = doc->automaticKeyposes();
    QVERIFY(automatic.size() >= 4);
    const int mine = (automatic[0] + automatic[1]) / 2; // added in the window
    const int theirs = (automatic[1] + automatic[2]) / 2; // added outside
    const int theirsRemoved = automatic[3]; // an automatic keypose removed outside

    // The window's own edit reaches the database.
    QSignalSpy stored(&w, &LibraryWindow::editsStored);
    w.clipDocument()->playback()->seekFrame(mine);
    w.clipView()->addKeyposeAtCurrentFrame();
    QVERIFY(waitFor(stored, 10000));

    // Another writer: a second Library object on the same folder (its own connection, as a
    // `keypose-cli edit` process has).
    {
        auto other = library::Library::open(m_root.toStdString());
        other->setOverride(id, theirs, true);
        other->setOverride(id, theirsRemoved, false);
    }

    // The window notices within its polling period (no call from the test).
    QSignalSpy merged(&w, &LibraryWindow::outsideChangesMerged);
    QVERIFY(waitFor(merged, 5000));
    QCOMPARE(merged.takeFirst().at(1).toInt(), 2);
    QVERIFY(doc->isKeypose(mine));
    QVERIFY(doc->isKeypose(theirs));
    QVERIFY(!doc->isKeypose(theirsRemoved));
    QVERIFY(!w.clipDocument()->annotations()->hasUnsaved(AnnotationKind::Edits));

    // The window's next edit stores its own frame only: the outside ones stay in the database.
    const int mine2 = (automatic[2] + automatic[3]) / 2;
    stored.clear();
    w.clipDocument()->playback()->seekFrame(mine2);
    w.clipView()->addKeyposeAtCurrentFrame();
    QVERIFY(waitFor(stored, 10000));
    KeyposeEdits db = w.library()->edits(id);
    QCOMPARE(db.overrides.size(), size_t(4));
    QVERIFY(db.overrides.at(mine) && db.overrides.at(mine2) && db.overrides.at(theirs));
    QVERIFY(!db.overrides.at(theirsRemoved));

    // Undo undoes the window's own changes, one frame each, never the merged ones.
    QUndoStack* undo = doc->undoStack();
    QCOMPARE(undo->count(), 2);
    stored.clear();
    undo->undo();
    QVERIFY(waitFor(stored, 10000));
    stored.clear();
    undo->undo();
    QVERIFY(waitFor(stored, 10000));
    QVERIFY(!doc->isKeypose(mine) && !doc->isKeypose(mine2));
    QVERIFY(doc->isKeypose(theirs) && !doc->isKeypose(theirsRemoved));
    db = w.library()->edits(id);
    QCOMPARE(db.overrides.size(), size_t(2));
    QVERIFY(db.overrides.at(theirs) && !db.overrides.at(theirsRemoved));
    // The open clip's tile: the automatic keyposes, less one, plus one.
    const library::ClipRow* tile = w.model()->clipById(id);
    QVERIFY(tile);
    QVERIFY(has(tile->keyposes, theirs) && !has(tile->keyposes, theirsRemoved));
    QCOMPARE(tile->keyposes.size(), automatic.size());
}

void TestLibraryOutside::outsideTruthMergedAndKept()
{
    LibraryWindow& w = *m_window;
    const qint64 id = idOf(*w.library(), "07_01.bvh");
    if (!w.isShowingClip())
        QVERIFY(openClip(w, id));
    KeyposeDocument* doc = w.clipDocument()->document();
    const int n = doc->clip()->motion.frameCount();

    // Outside: ground truth with two marks.
    GroundTruth t;
    t.clip = "07_01.bvh";
    t.category = "walk";
    t.frames = {n / 5, 2 * n / 5};
    t.madeBy = "outside";
    // Another Library object (its own connection), as the CLI's would be: the window's own
    // writes are not outside changes.
    library::Library::open(m_root.toStdString())->setTruth(id, t);
    QSignalSpy merged(&w, &LibraryWindow::outsideChangesMerged);
    QVERIFY(QTest::qWaitFor([&] { return doc->truth().has_value(); }, 5000));
    QCOMPARE(doc->truth()->frames, t.frames);

    // The window marks a third frame; meanwhile another writer marks a fourth.
    const int mine = 3 * n / 5;
    const int theirs = 4 * n / 5;
    QSignalSpy saved(w.clipDocument()->annotations(), &AnnotationStore::saved);
    {
        auto other = library::Library::open(m_root.toStdString());
        GroundTruth more = *other->truth(id);
        more.frames.push_back(theirs);
        other->setTruth(id, more);
    }
    w.clipDocument()->playback()->seekFrame(mine);
    w.clipView()->toggleTruthAtCurrentFrame(); // saved before the window has merged "theirs"
    QVERIFY(waitFor(saved, 10000));
    const std::optional<GroundTruth> db = w.library()->truth(id);
    QVERIFY(db.has_value());
    QCOMPARE(db->frames, (std::vector<int> {n / 5, 2 * n / 5, mine, theirs}));
    // And the window shows the outside mark once it has merged.
    QVERIFY(QTest::qWaitFor([&] { return doc->isTruthFrame(theirs); }, 5000));
    QVERIFY(doc->isTruthFrame(mine));
}

void TestLibraryOutside::otherClipsTilesFollow()
{
    LibraryWindow& w = *m_window;
    const qint64 id = idOf(*w.library(), "07_02.bvh");
    QVERIFY(id > 0);
    const library::ClipRow before = *w.model()->clipById(id);
    QVERIFY(before.keyposes.size() >= 2);
    QVERIFY(!before.edited);
    const int frame = (before.keyposes[0] + before.keyposes[1]) / 2;
    QSignalSpy refreshed(&w, &LibraryWindow::tilesRefreshed);
    {
        auto other = library::Library::open(m_root.toStdString());
        other->setOverride(id, frame, true);
    }
    // (A refresh started before this write may end first: wait for the row itself.)
    QVERIFY(QTest::qWaitFor(
        [&] {
            const library::ClipRow* r = w.model()->clipById(id);
            return r && r->edited;
        },
        5000));
    QVERIFY(!refreshed.isEmpty());
    const library::ClipRow* after = w.model()->clipById(id);
    QVERIFY(has(after->keyposes, frame));
    QCOMPARE(after->keyposes.size(), before.keyposes.size() + 1);
}

// A soak (bounded: KEYPOSE_SOAK_SECONDS, default 60 under CI=true, 15 otherwise): the window
// edits one clip frame after frame while a `keypose-cli edit --script` process edits the same
// clip and `keypose-cli list` processes read the library in a loop. Afterwards every edit the
// script acknowledged ("ok N") and every edit the window made is in library.db, the window's
// document equals what is stored, and nothing was set aside as damaged.
void TestLibraryOutside::windowAndScriptsSoak()
{
    LibraryWindow& w = *m_window;
    const qint64 id = idOf(*w.library(), "07_01.bvh");
    if (!w.isShowingClip())
        QVERIFY(openClip(w, id));
    KeyposeDocument* doc = w.clipDocument()->document();
    const int frames = doc->clip()->motion.frameCount();
    const std::vector<int> automatic = doc->automaticKeyposes();
    const auto isAutomatic = [&](int f) { return has(automatic, f); };
    const int seconds = qEnvironmentVariableIsSet("KEYPOSE_SOAK_SECONDS")
        ? qEnvironmentVariableIntValue("KEYPOSE_SOAK_SECONDS")
        : (keypose::test::inCi() ? 60 : 15);

    // The script's frames (≡ 1 mod 4) and the window's (≡ 3 mod 4): disjoint, none automatic,
    // none marked by the earlier cases.
    const KeyposeEdits before = w.library()->edits(id);
    std::vector<int> scriptFrames, windowFrames;
    for (int f = 1; f < frames; ++f) {
        if (isAutomatic(f) || before.overrides.count(f) || doc->isKeypose(f))
            continue;
        if (f % 4 == 1)
            scriptFrames.push_back(f);
        else if (f % 4 == 3)
            windowFrames.push_back(f);
    }
    QVERIFY(scriptFrames.size() > 50 && windowFrames.size() > 50);
    // The script adds its frames, the next run removes them, and so on; the window does the
    // same with its own frames, one undoable edit each.
    QTemporaryDir tmp;
    const auto writeScript = [&](const QString& name, char op) {
        QFile script(tmp.filePath(name));
        if (!script.open(QIODevice::WriteOnly))
            return QString();
        for (int f : scriptFrames)
            script.write(QStringLiteral("07_01.bvh %1%2\n").arg(QChar(op)).arg(f).toUtf8());
        return script.fileName();
    };
    const QString addScript = writeScript(QStringLiteral("add.txt"), '+');
    const QString removeScript = writeScript(QStringLiteral("remove.txt"), '-');
    QVERIFY(!addScript.isEmpty() && !removeScript.isEmpty());

    const QString cli = QStringLiteral(KEYPOSE_CLI);
    QProcess writer;
    int writerRuns = 0, acknowledged = 0;
    QString writerError;
    const auto startWriter = [&] {
        writer.start(cli, {QStringLiteral("edit"), m_root, QStringLiteral("--script"),
                           writerRuns % 2 == 0 ? addScript : removeScript});
        ++writerRuns;
    };
    const auto collectWriter = [&] {
        if (writer.exitCode() != 0)
            writerError = QString::fromUtf8(writer.readAllStandardError());
        acknowledged += int(QString::fromUtf8(writer.readAllStandardOutput())
                                .split('\n')
                                .filter(QRegularExpression(QStringLiteral("^ok ")))
                                .size());
    };
    startWriter();
    QVERIFY(writer.waitForStarted());
    std::vector<std::unique_ptr<QProcess>> readers;
    int listRuns = 0, listFailures = 0;
    QString listError;
    auto startReader = [&] {
        auto p = std::make_unique<QProcess>();
        QProcess* raw = p.get();
        connect(raw, &QProcess::finished, this, [&, raw](int code, QProcess::ExitStatus) {
            ++listRuns;
            if (code != 0) {
                ++listFailures;
                listError = QString::fromUtf8(raw->readAllStandardError());
            }
        });
        raw->start(cli, {QStringLiteral("list"), m_root, QStringLiteral("--json"),
                         QStringLiteral("-")});
        readers.push_back(std::move(p));
    };

    QElapsedTimer clock;
    clock.start();
    size_t step = 0;
    std::map<int, bool> windowState; // frame → keypose, as the window last set it
    while (clock.elapsed() < seconds * 1000) {
        int running = 0; // two readers at a time, restarted as they end
        for (const auto& r : readers)
            running += r->state() != QProcess::NotRunning;
        while (running++ < 2)
            startReader();
        if (writer.state() == QProcess::NotRunning) {
            collectWriter();
            startWriter();
        }
        const int f = windowFrames[step % windowFrames.size()];
        const bool on = (step / windowFrames.size()) % 2 == 0;
        ++step;
        doc->undoStack()->push(new SetKeyposeCommand(doc, f, on));
        windowState[f] = on;
        QTest::qWait(40);
    }
    QVERIFY(writer.state() == QProcess::NotRunning || writer.waitForFinished(120000));
    collectWriter();
    for (const auto& r : readers)
        QVERIFY(r->state() == QProcess::NotRunning || r->waitForFinished(60000));
    QTest::qWait(50);
    QVERIFY2(writerError.isEmpty(), qPrintable(writerError));
    QCOMPARE(acknowledged, writerRuns * int(scriptFrames.size()));
    QVERIFY2(listFailures == 0, qPrintable(listError));
    QVERIFY(listRuns >= 2);
    QVERIFY(w.clipDocument()->annotations()->flush(AnnotationKind::Edits));
    const bool scriptOn = writerRuns % 2 == 1; // the last run added

    // Everything acknowledged is stored; the window shows it once it has merged.
    const KeyposeEdits db = w.library()->edits(id);
    for (int f : scriptFrames) // not automatic keyposes: on = an override, off = none
        QVERIFY2(db.overrides.count(f) == (scriptOn ? 1u : 0u), qPrintable(QString::number(f)));
    for (const auto& [f, on] : windowState)
        QVERIFY2(db.overrides.count(f) == (on ? 1u : 0u), qPrintable(QString::number(f)));
    w.checkOutsideChanges();
    QVERIFY(QTest::qWaitFor([&] { return doc->edits() == w.library()->edits(id); }, 5000));
    QCOMPARE(w.library()->clip(id)->keyposes, doc->keyposes());
    QDirIterator aside(m_root, {QStringLiteral("*damaged*")}, QDir::Files | QDir::Hidden,
                       QDirIterator::Subdirectories);
    QVERIFY2(!aside.hasNext(), qPrintable(aside.hasNext() ? aside.next() : QString()));
    qInfo("soak: %d s, %zu window edits, %d script edits in %d runs, %d list runs", seconds,
          step, acknowledged, writerRuns, listRuns);
}

QTEST_MAIN(TestLibraryOutside)
#include "test_library_outside.moc"
