// Many clips at once in the library window (issue 17) on a temporary copy of ten real clips:
// Ctrl/Shift-click and Shift+arrows select in the shown order (ranges counted here by hand),
// Ctrl+A selects every shown clip, a rating key on a 3-clip selection stores it on those 3 (read
// back through a second Library), and the batch actions: thumbnails pixel-equal to what
// `keypose-cli thumbnails` writes for each clip (file names computed from the model's keyposes),
// contact sheets equal to the CLI's sheet, keypose lists with the model's frames, a missing file
// failing alone, Cancel after the first clip, copied paths and revealed folders. The tile's
// context menu offers them for a selected clip only. KEYPOSE_BATCH_SCREENSHOT=FILE saves the
// window's grab with a multi-selection and the batch progress. GL (Xvfb), label "gl".
#include "tests/qt_test_support.h"
#include "ui/library/batch_actions.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QContextMenuEvent>
#include <QDirIterator>
#include <QFile>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QMenu>
#include <QProcess>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>
#include <set>
#include <unistd.h>

using namespace keypose;
using namespace keypose::ui;

namespace QTest {
template <> char* toString(const std::set<int>& rows)
{
    QStringList out;
    for (int r : rows)
        out << QString::number(r);
    return qstrdup(qPrintable(QLatin1Char('{') + out.join(',') + QLatin1Char('}')));
}
} // namespace QTest

namespace {

const char* const kClips[]
    = { "bvh/02_01.bvh", "bvh/02_03.bvh", "bvh/05_20.bvh", "bvh/07_01.bvh", "bvh/07_02.bvh",
          "bvh/07_03.bvh", "bvh/08_01.bvh", "bvh/09_01.bvh", "bvh/12_01.bvh", "bvh/13_10.bvh" };

bool waitFor(QSignalSpy& spy, int ms)
{
    return QTest::qWaitFor([&] { return !spy.isEmpty(); }, ms);
}

// Every file under `dir`, relative to it, '/' separated.
std::set<QString> filesUnder(const QString& dir)
{
    std::set<QString> out;
    QDirIterator it(dir, QDir::Files, QDirIterator::Subdirectories);
    while (it.hasNext())
        out.insert(QDir(dir).relativeFilePath(it.next()));
    return out;
}

// The thumbnail names `keypose-cli thumbnails` gives, worked out here: "<base>_<frame>.png", the
// frame zero-padded to the digit count of the clip's last frame index.
QStringList expectedThumbnails(const library::ClipRow& row)
{
    const QString base = QFileInfo(QString::fromStdString(row.relPath)).completeBaseName();
    const int digits = int(QString::number(std::max(0, row.frames - 1)).size());
    QStringList out;
    for (int f : row.keyposes)
        out << QStringLiteral("%1_%2.png").arg(base).arg(f, digits, 10, QChar('0'));
    return out;
}

} // namespace

class TestLibraryBatch : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void init();
    void ctrlAndShiftClickSelectInTheShownOrder();
    void shiftArrowsExtendFromTheAnchor();
    void ctrlASelectsEveryShownClip();
    void rubberBandSelectsTheTilesItCrosses();
    void ratingKeyOnAThreeClipSelectionStoresOnThoseThree();
    void contextMenuOffersBatchForASelectedClip();
    void batchThumbnailsEqualTheCommandLine();
    void batchContactSheetsEqualTheCommandLine();
    void batchKeyposeListsHoldTheModelsKeyposes();
    void aMissingFileFailsAloneAndTheOthersExport();
    void cancelStopsAfterTheCurrentClip();
    void destroyingTheRunnerMidBatchStopsIt();
    void copyPathsAndRevealFolders();
    void batchIntoAReadOnlyFolderFailsEachClip();
    void screenshotOfABatchOnAMultiSelection();

private:
    qint64 idOf(const char* rel) const;
    const library::ClipRow& rowOf(const char* rel) const;
    QPoint centreOf(int row) const;
    void click(int row, Qt::KeyboardModifiers mods = {});
    std::set<int> selectedRows() const;
    std::unique_ptr<library::Library> second() const
    {
        return library::Library::open(m_root.toStdString());
    }
    // Runs `keypose-cli thumbnails CLIP --out OUT [--sheet]`; true on exit code 0.
    bool runCli(const QString& clip, const QString& out, bool sheet) const;
    BatchReport runBatch(BatchKind kind, const QString& folder, const std::vector<qint64>& clips);

    QTemporaryDir m_dir;
    QString m_root;
    std::unique_ptr<LibraryWindow> m_window;
};

void TestLibraryBatch::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", probe);
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(m_dir.isValid());
    // The library's databases in this run's folder (also as nobody, whose HOME is /tmp).
    qputenv("XDG_DATA_HOME", m_dir.filePath(QStringLiteral("data")).toLocal8Bit());
    m_root = m_dir.filePath(QStringLiteral("lib"));
    for (const char* rel : kClips) {
        const QString target = QDir(m_root).filePath(QLatin1String(rel));
        QDir().mkpath(QFileInfo(target).absolutePath());
        QVERIFY2(
            QFile::copy(QDir(keypose::test::mocapDir()).filePath(QLatin1String(rel)), target), rel);
    }
    m_window = std::make_unique<LibraryWindow>();
    m_window->setInteractive(false);
    m_window->resize(1400, 900);
    m_window->show();
    QVERIFY(QTest::qWaitForWindowExposed(m_window.get()));
    m_window->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(m_window.get()));
    QSignalSpy opened(m_window.get(), &LibraryWindow::libraryOpened);
    QSignalSpy indexed(m_window.get(), &LibraryWindow::indexingFinished);
    m_window->openLibrary(m_root);
    QVERIFY(waitFor(opened, 30000));
    QVERIFY(waitFor(indexed, 120000));
    QCOMPARE(m_window->model()->rowCount(), int(std::size(kClips)));
    m_window->setGridMode(true);
}

void TestLibraryBatch::init()
{
    m_window->setFilter(LibraryFilter {});
    m_window->setGridMode(true);
    m_window->grid()->clearSelection();
}

qint64 TestLibraryBatch::idOf(const char* rel) const
{
    return rowOf(rel).id;
}

const library::ClipRow& TestLibraryBatch::rowOf(const char* rel) const
{
    for (const library::ClipRow& r : m_window->model()->clips())
        if (r.relPath == rel)
            return r;
    qFatal("no clip %s", rel);
}

QPoint TestLibraryBatch::centreOf(int row) const
{
    LibraryGridView* g = m_window->grid();
    const QModelIndex index = m_window->filterModel()->index(row, 0);
    g->scrollTo(index);
    return g->visualRect(index).center();
}

void TestLibraryBatch::click(int row, Qt::KeyboardModifiers mods)
{
    QTest::mouseClick(m_window->grid()->viewport(), Qt::LeftButton, mods, centreOf(row));
}

std::set<int> TestLibraryBatch::selectedRows() const
{
    std::set<int> rows;
    for (const QModelIndex& i : m_window->grid()->selectionModel()->selectedIndexes())
        if (i.column() == 0)
            rows.insert(i.row());
    return rows;
}

bool TestLibraryBatch::runCli(const QString& clip, const QString& out, bool sheet) const
{
    QProcess cli;
    QStringList args { QStringLiteral("thumbnails"), clip, QStringLiteral("--out"), out };
    if (sheet)
        args << QStringLiteral("--sheet");
    cli.start(QStringLiteral(KEYPOSE_CLI), args);
    if (!cli.waitForFinished(120000))
        return false;
    if (cli.exitCode() != 0)
        qWarning("%s", cli.readAllStandardError().constData());
    return cli.exitStatus() == QProcess::NormalExit && cli.exitCode() == 0;
}

BatchReport TestLibraryBatch::runBatch(
    BatchKind kind, const QString& folder, const std::vector<qint64>& clips)
{
    QSignalSpy finished(m_window->batch(), &BatchRunner::finished);
    if (!m_window->startBatch(kind, folder, clips))
        return {};
    if (!QTest::qWaitFor([&] { return !finished.isEmpty(); }, 120000))
        return {};
    return m_window->batch()->lastReport();
}

void TestLibraryBatch::ctrlAndShiftClickSelectInTheShownOrder()
{
    LibraryGridView* g = m_window->grid();
    // The grid wraps: rows 0..9 run over more than one line of tiles.
    QVERIFY(centreOf(7).y() > centreOf(0).y());
    click(0);
    QCOMPARE(selectedRows(), (std::set<int> { 0 }));
    click(2, Qt::ControlModifier);
    click(4, Qt::ControlModifier);
    QCOMPARE(selectedRows(), (std::set<int> { 0, 2, 4 }));
    // Shift: from the last clicked tile (4) to 7, in the shown order, replacing the rest.
    click(7, Qt::ShiftModifier);
    QCOMPARE(selectedRows(), (std::set<int> { 4, 5, 6, 7 }));
    // Ctrl+Shift adds the range 4..1.
    click(1, Qt::ControlModifier | Qt::ShiftModifier);
    QCOMPARE(selectedRows(), (std::set<int> { 1, 2, 3, 4, 5, 6, 7 }));
    QVERIFY2(m_window->findChild<QLabel*>(QStringLiteral("libraryCounts"))
                 ->text()
                 .contains(QStringLiteral("7 selected")),
        qPrintable(m_window->findChild<QLabel*>(QStringLiteral("libraryCounts"))->text()));
    QCOMPARE(m_window->selectedClips().size(), size_t(7));
    // Opening still opens the current (last clicked) clip.
    QCOMPARE(g->currentIndex().row(), 1);
}

void TestLibraryBatch::shiftArrowsExtendFromTheAnchor()
{
    LibraryGridView* g = m_window->grid();
    click(1);
    g->setFocus();
    // Tiles per line, counted from their positions.
    int columns = 0;
    for (int r = 0; r < m_window->filterModel()->rowCount(); ++r)
        columns += centreOf(r).y() == centreOf(0).y();
    QVERIFY(columns >= 2 && columns < 9);
    QTest::keyClick(g, Qt::Key_Right, Qt::ShiftModifier);
    QCOMPARE(selectedRows(), (std::set<int> { 1, 2 }));
    QTest::keyClick(g, Qt::Key_Down, Qt::ShiftModifier); // one line down: row 2 + columns
    std::set<int> expected;
    for (int r = 1; r <= 2 + columns; ++r)
        expected.insert(r);
    QCOMPARE(selectedRows(), expected);
    QTest::keyClick(g, Qt::Key_Left); // no Shift: one tile again
    QCOMPARE(selectedRows(), (std::set<int> { 1 + columns }));
}

void TestLibraryBatch::ctrlASelectsEveryShownClip()
{
    LibraryFilter f;
    f.text = QStringLiteral("07_");
    m_window->setFilter(f);
    std::set<qint64> expected; // from a second connection, not the window's model
    for (const library::ClipRow& r : second()->clips())
        if (r.relPath.find("07_") != std::string::npos)
            expected.insert(r.id);
    QCOMPARE(expected.size(), size_t(3));
    QCOMPARE(m_window->filterModel()->rowCount(), 3);
    click(0);
    QTest::keyClick(m_window->grid(), Qt::Key_A, Qt::ControlModifier);
    const std::vector<qint64> got = m_window->selectedClips();
    QCOMPARE(std::set<qint64>(got.begin(), got.end()), expected);
}

void TestLibraryBatch::rubberBandSelectsTheTilesItCrosses()
{
    LibraryGridView* g = m_window->grid();
    g->scrollToTop();
    const int n = m_window->filterModel()->rowCount();
    const QRect last = g->visualRect(m_window->filterModel()->index(n - 1, 0));
    // From the empty spot below the last line of tiles, up to the middle of the second tile.
    const QPoint from(g->viewport()->width() - 4, last.bottom() + 20);
    QVERIFY(from.y() < g->viewport()->height() && !g->indexAt(from).isValid());
    const QPoint to = g->visualRect(m_window->filterModel()->index(1, 0)).center();
    std::set<int> expected; // the tiles the rectangle touches, from their rectangles
    const QRect band = QRect(from, to).normalized();
    for (int r = 0; r < n; ++r)
        if (g->visualRect(m_window->filterModel()->index(r, 0)).intersects(band))
            expected.insert(r);
    QVERIFY(expected.size() >= 3 && int(expected.size()) < n);
    QTest::mousePress(g->viewport(), Qt::LeftButton, {}, from);
    for (int i = 1; i <= 10; ++i)
        QTest::mouseMove(g->viewport(), from + (to - from) * i / 10);
    QTest::mouseRelease(g->viewport(), Qt::LeftButton, {}, to);
    QCOMPARE(selectedRows(), expected);
}

void TestLibraryBatch::ratingKeyOnAThreeClipSelectionStoresOnThoseThree()
{
    click(m_window->filterModel()->indexOfId(idOf("bvh/02_03.bvh")).row());
    click(m_window->filterModel()->indexOfId(idOf("bvh/08_01.bvh")).row(), Qt::ControlModifier);
    click(m_window->filterModel()->indexOfId(idOf("bvh/13_10.bvh")).row(), Qt::ControlModifier);
    QCOMPARE(m_window->selectedClips().size(), size_t(3));
    m_window->activateWindow();  // another test's window may have been activated meanwhile
    QVERIFY(QTest::qWaitForWindowActive(m_window.get()));
    m_window->grid()->setFocus();
    QVERIFY(QTest::qWaitFor([&] { return m_window->grid()->hasFocus(); }, 5000));
    QTest::keyClick(m_window->grid(), Qt::Key_4);
    const std::set<std::string> rated { "bvh/02_03.bvh", "bvh/08_01.bvh", "bvh/13_10.bvh" };
    for (const library::ClipRow& r : second()->clips())
        QCOMPARE(r.rating, rated.count(r.relPath) ? 4 : 0);
    // Alt+2 (yellow) on the same three; then 0 clears their rating again.
    QTest::keyClick(m_window->grid(), Qt::Key_2, Qt::AltModifier);
    for (const library::ClipRow& r : second()->clips())
        QCOMPARE(r.label == library::ColourLabel::None, !rated.count(r.relPath));
    QTest::keyClick(m_window->grid(), Qt::Key_0);
    QTest::keyClick(m_window->grid(), Qt::Key_2, Qt::AltModifier); // toggled off
    for (const library::ClipRow& r : second()->clips()) {
        QCOMPARE(r.rating, 0);
        QCOMPARE(r.label, library::ColourLabel::None);
    }
}

void TestLibraryBatch::contextMenuOffersBatchForASelectedClip()
{
    click(0);
    click(3, Qt::ControlModifier);
    auto menuAt = [&](int row) {
        QString text;
        bool batch = false;
        QTimer::singleShot(300, this, [&] {
            if (auto* menu = qobject_cast<QMenu*>(QApplication::activePopupWidget())) {
                QAction* a = menu->findChild<QAction*>(QStringLiteral("actionBatchThumbnails"));
                batch = a && menu->actions().contains(a);
                text = a ? a->text() : QString();
                menu->close();
            }
        });
        const QPoint at = centreOf(row);
        QContextMenuEvent event(
            QContextMenuEvent::Mouse, at, m_window->grid()->viewport()->mapToGlobal(at));
        QApplication::sendEvent(m_window->grid()->viewport(), &event);
        return std::make_pair(batch, text);
    };
    const auto [onSelected, text] = menuAt(3);
    QVERIFY(onSelected);
    QVERIFY2(text.contains(QStringLiteral("2 clips")), qPrintable(text));
    QVERIFY(!menuAt(5).first); // not in the selection: Open, Find Similar, curating only
}

void TestLibraryBatch::batchThumbnailsEqualTheCommandLine()
{
    const char* picked[] = { "bvh/02_01.bvh", "bvh/07_02.bvh", "bvh/09_01.bvh" };
    std::vector<qint64> ids;
    std::set<QString> expected;
    for (const char* rel : picked) {
        const library::ClipRow& row = rowOf(rel);
        QVERIFY(!row.keyposes.empty());
        ids.push_back(row.id);
        const QString folder = QString::fromLatin1(rel).chopped(4); // "bvh/02_01"
        for (const QString& name : expectedThumbnails(row))
            expected.insert(folder + QLatin1Char('/') + name);
    }
    QTemporaryDir out;
    const BatchReport r = runBatch(BatchKind::Thumbnails, out.path(), ids);
    QCOMPARE(r.total, 3);
    QCOMPARE(r.done, 3);
    QVERIFY2(r.failures.isEmpty(), qPrintable(r.failures.join('\n')));
    QCOMPARE(filesUnder(out.path()), expected);
    QCOMPARE(r.written.size(), qsizetype(expected.size()));
    // Each picture as the command line draws it for that clip (its own analysis), pixel-equal.
    for (const char* rel : picked) {
        QTemporaryDir cliOut;
        QVERIFY(runCli(QDir(m_root).filePath(QLatin1String(rel)), cliOut.path(), false));
        const QString folder = QDir(out.path()).filePath(QString::fromLatin1(rel).chopped(4));
        QCOMPARE(filesUnder(cliOut.path()), filesUnder(folder));
        for (const QString& name : filesUnder(folder)) {
            const QImage mine(QDir(folder).filePath(name));
            const QImage cli(QDir(cliOut.path()).filePath(name));
            QVERIFY(!mine.isNull());
            QCOMPARE(mine.size(), QSize(320, 320));
            QVERIFY2(mine == cli, qPrintable(name));
        }
    }
}

void TestLibraryBatch::batchContactSheetsEqualTheCommandLine()
{
    const char* picked[] = { "bvh/05_20.bvh", "bvh/12_01.bvh" };
    std::vector<qint64> ids { idOf(picked[0]), idOf(picked[1]) };
    QTemporaryDir out;
    const BatchReport r = runBatch(BatchKind::ContactSheets, out.path(), ids);
    QVERIFY2(r.failures.isEmpty(), qPrintable(r.failures.join('\n')));
    // One sheet per clip and nothing else (no thumbnails, no scratch folder left).
    QCOMPARE(filesUnder(out.path()),
        (std::set<QString> {
            QStringLiteral("bvh/05_20_sheet.png"), QStringLiteral("bvh/12_01_sheet.png") }));
    for (const char* rel : picked) {
        QTemporaryDir cliOut;
        QVERIFY(runCli(QDir(m_root).filePath(QLatin1String(rel)), cliOut.path(), true));
        const QImage mine(
            QDir(out.path()).filePath(QString::fromLatin1(rel).chopped(4) + "_sheet.png"));
        const QImage cli(QDir(cliOut.path()).filePath(QStringLiteral("sheet.png")));
        QVERIFY(!cli.isNull());
        QVERIFY2(mine == cli, rel);
    }
}

void TestLibraryBatch::batchKeyposeListsHoldTheModelsKeyposes()
{
    const char* picked[] = { "bvh/02_03.bvh", "bvh/07_03.bvh", "bvh/13_10.bvh" };
    std::vector<qint64> ids;
    for (const char* rel : picked)
        ids.push_back(idOf(rel));
    QTemporaryDir out;
    BatchReport r = runBatch(BatchKind::KeyposesJson, out.path(), ids);
    QVERIFY2(r.failures.isEmpty(), qPrintable(r.failures.join('\n')));
    r = runBatch(BatchKind::KeyposesCsv, out.path(), ids);
    QVERIFY2(r.failures.isEmpty(), qPrintable(r.failures.join('\n')));
    QCOMPARE(filesUnder(out.path()).size(), size_t(6));
    for (const char* rel : picked) {
        const library::ClipRow& row = rowOf(rel);
        const QString base = QDir(out.path()).filePath(QString::fromLatin1(rel).chopped(4));
        QFile json(base + "_keyposes.json");
        QVERIFY(json.open(QIODevice::ReadOnly));
        const QJsonArray list = QJsonDocument::fromJson(json.readAll())["keyposes"].toArray();
        std::vector<int> frames;
        for (const QJsonValue& v : list)
            frames.push_back(v["frame"].toInt());
        QCOMPARE(frames, row.keyposes);
        QFile csv(base + "_keyposes.csv");
        QVERIFY(csv.open(QIODevice::ReadOnly));
        const QList<QByteArray> lines = csv.readAll().trimmed().split('\n');
        QCOMPARE(lines.first(), QByteArray("frame,time,intensity,rank,origin"));
        QCOMPARE(lines.size(), qsizetype(row.keyposes.size() + 1));
        for (size_t i = 0; i < row.keyposes.size(); ++i)
            QCOMPARE(lines[qsizetype(i + 1)].split(',').first().toInt(), row.keyposes[i]);
    }
}

void TestLibraryBatch::aMissingFileFailsAloneAndTheOthersExport()
{
    // A copy of 08_01 whose file goes away after indexing: the window still lists it.
    const QString extra = QDir(m_root).filePath(QStringLiteral("gone/08_01_copy.bvh"));
    QDir().mkpath(QFileInfo(extra).absolutePath());
    QFile source(QDir(keypose::test::mocapDir()).filePath(QStringLiteral("bvh/08_01.bvh")));
    QVERIFY(source.open(QIODevice::ReadOnly));
    QByteArray bytes = source.readAll();
    bytes.append("\n"); // another content hash: a clip of its own, not a move of 08_01
    QFile copy(extra);
    QVERIFY(copy.open(QIODevice::WriteOnly) && copy.write(bytes) == bytes.size());
    copy.close();
    QSignalSpy indexed(m_window.get(), &LibraryWindow::indexingFinished);
    m_window->rescan();
    QVERIFY(waitFor(indexed, 120000));
    const library::ClipRow& gone = rowOf("gone/08_01_copy.bvh");
    QVERIFY(gone.analysed);
    const qint64 goneId = gone.id;
    QVERIFY(QFile::remove(extra));
    const std::vector<qint64> ids { idOf("bvh/02_01.bvh"), goneId, idOf("bvh/09_01.bvh") };
    QTemporaryDir out;
    const BatchReport r = runBatch(BatchKind::Thumbnails, out.path(), ids);
    QCOMPARE(r.done, 3);
    QCOMPARE(r.failures.size(), 1);
    QVERIFY2(r.failures[0].startsWith(QStringLiteral("gone/08_01_copy.bvh: ")),
        qPrintable(r.failures[0]));
    QVERIFY2(r.summary().startsWith(QStringLiteral("1 of 3 failed: gone/08_01_copy.bvh")),
        qPrintable(r.summary()));
    QCOMPARE(m_window->lastMessage(), r.summary());
    // The clips before and after it were exported whole.
    std::set<QString> expected;
    for (const char* rel : { "bvh/02_01.bvh", "bvh/09_01.bvh" })
        for (const QString& name : expectedThumbnails(rowOf(rel)))
            expected.insert(QString::fromLatin1(rel).chopped(4) + QLatin1Char('/') + name);
    QCOMPARE(filesUnder(out.path()), expected);
}

void TestLibraryBatch::cancelStopsAfterTheCurrentClip()
{
    std::vector<qint64> ids;
    for (const char* rel : kClips)
        ids.push_back(idOf(rel));
    BatchRunner* batch = m_window->batch();
    // Cancel at the first progress signal, on the batch's own thread: the clip it announces is
    // still done, none after it.
    int signals_ = 0;
    const QMetaObject::Connection c = connect(
        batch, &BatchRunner::progress, batch,
        [&](int, int, const QString&) {
            if (signals_++ == 0)
                batch->cancel();
        },
        Qt::DirectConnection);
    QTemporaryDir out;
    const BatchReport r = runBatch(BatchKind::Thumbnails, out.path(), ids);
    disconnect(c);
    QVERIFY(r.cancelled);
    QCOMPARE(r.total, 10);
    QCOMPARE(r.done, 1);
    QCOMPARE(signals_, 1);
    QCOMPARE(r.summary(), QStringLiteral("Cancelled: 1 of 10 clips done"));
    std::set<QString> expected;
    for (const QString& name : expectedThumbnails(rowOf(kClips[0])))
        expected.insert(QString::fromLatin1(kClips[0]).chopped(4) + QLatin1Char('/') + name);
    QCOMPARE(filesUnder(out.path()), expected);
    QVERIFY(m_window->batchProgress()->isHidden());
}

void TestLibraryBatch::destroyingTheRunnerMidBatchStopsIt()
{
    std::vector<library::ClipRow> rows;
    for (const char* rel : kClips)
        rows.push_back(rowOf(rel));
    QTemporaryDir out;
    auto runner = std::make_unique<BatchRunner>();
    std::atomic<int> announced { 0 };
    connect(
        runner.get(), &BatchRunner::progress, runner.get(),
        [&](int, int, const QString&) { ++announced; }, Qt::DirectConnection);
    BatchOptions options;
    options.folder = out.path();
    QVERIFY(runner->start(m_window->library()->location(), rows, options));
    QVERIFY(!runner->start(m_window->library()->location(), rows, options)); // one at a time
    QVERIFY(QTest::qWaitFor([&] { return announced > 0; }, 60000));
    runner.reset(); // cancels; waits for the current clip only
    const int seen = announced;
    QVERIFY2(seen < 10, qPrintable(QString::number(seen)));
    // No clip was begun after the destructor returned; at most the ones announced have files.
    std::set<QString> folders;
    for (const QString& f : filesUnder(out.path()))
        folders.insert(QFileInfo(f).path());
    QVERIFY(int(folders.size()) <= seen);
    QTest::qWait(200);
    QCOMPARE(int(announced), seen);
}

void TestLibraryBatch::copyPathsAndRevealFolders()
{
    const std::vector<qint64> ids { idOf("bvh/07_01.bvh"), idOf("bvh/12_01.bvh") };
    const QString root = QFileInfo(m_root).canonicalFilePath();
    const QString expected = root + "/bvh/07_01.bvh\n" + root + "/bvh/12_01.bvh";
    QCOMPARE(m_window->copyClipPaths(ids), expected);
    QCOMPARE(QApplication::clipboard()->text(), expected);
    // Both in bvh/: one folder to open.
    QCOMPARE(m_window->revealClips(ids), (QList<QUrl> { QUrl::fromLocalFile(root + "/bvh") }));
}

void TestLibraryBatch::batchIntoAReadOnlyFolderFailsEachClip()
{
    if (geteuid() == 0)
        QSKIP("root ignores permissions; keypose_library_batch_unprivileged runs this as nobody");
    QTemporaryDir out;
    QVERIFY(QFile::setPermissions(out.path(), QFile::ReadOwner | QFile::ExeOwner));
    auto restore = qScopeGuard([&] {
        QFile::setPermissions(out.path(), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
    });
    const char* picked[] = { "bvh/02_01.bvh", "bvh/07_02.bvh", "bvh/09_01.bvh" };
    std::vector<qint64> ids;
    for (const char* rel : picked)
        ids.push_back(idOf(rel));
    const BatchReport r = runBatch(BatchKind::Thumbnails, out.path(), ids);
    QCOMPARE(r.done, 3);
    QCOMPARE(r.failures.size(), 3);
    for (int i = 0; i < 3; ++i)
        QVERIFY2(r.failures[i].startsWith(QLatin1String(picked[i]) + QStringLiteral(": ")),
            qPrintable(r.failures[i]));
    QVERIFY2(r.summary().startsWith(QStringLiteral("3 of 3 failed: bvh/02_01.bvh: ")),
        qPrintable(r.summary()));
    QCOMPARE(m_window->lastMessage(), r.summary());
    QVERIFY(filesUnder(out.path()).empty());
    // The keypose lists too (temp file + rename into the folder).
    const BatchReport lists = runBatch(BatchKind::KeyposesJson, out.path(), ids);
    QCOMPARE(lists.failures.size(), 3);
    QVERIFY(filesUnder(out.path()).empty());
}

void TestLibraryBatch::screenshotOfABatchOnAMultiSelection()
{
    const QString path = qEnvironmentVariable("KEYPOSE_BATCH_SCREENSHOT");
    if (path.isEmpty())
        QSKIP("KEYPOSE_BATCH_SCREENSHOT not set");
    LibraryWindow& w = *m_window;
    for (int r : { 0, 2, 3, 4, 6, 7 })
        w.grid()->selectionModel()->select(
            w.filterModel()->index(r, 0), QItemSelectionModel::Select);
    (void)QTest::qWaitFor(
        [&] {
            for (int r = 0; r < w.filterModel()->rowCount(); ++r)
                for (int frame : w.grid()->stripFramesAt(r))
                    if (!w.filterModel()->clipAt(r)->missing
                        && !w.thumbnails()->find({ w.filterModel()->idAt(r), frame }))
                        return false;
            return true;
        },
        60000);
    QTemporaryDir out;
    bool saved = false;
    connect(w.batch(), &BatchRunner::progress, this, [&](int done, int, const QString&) {
        if (done >= 2 && !saved && w.batch()->isRunning()) {
            QApplication::processEvents();
            saved = w.grab().save(path);
            w.batch()->cancel();
        }
    });
    QVERIFY(w.startBatch(BatchKind::ContactSheets, out.path()));
    QSignalSpy finished(w.batch(), &BatchRunner::finished);
    QVERIFY(QTest::qWaitFor([&] { return !finished.isEmpty(); }, 120000));
    QVERIFY(saved);
}

QTEST_MAIN(TestLibraryBatch)
#include "test_library_batch.moc"
