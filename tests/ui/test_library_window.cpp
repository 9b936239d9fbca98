// The library window on a temporary copy of the shared clips (../shared/mocap): open and index,
// every clip in the grid, thumbnails rendered off the UI thread and cached, filter, open a clip,
// edit it, go back (the tile's count has changed), next clip, the edit kept on re-open, a bad
// file under the problems filter after Rescan, and "find similar poses". Needs a GL context:
// run under Xvfb (label "gl").
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "tests/ui/test_library_support.h"
#include "ui/library/index_progress.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/library/similar_view.h"
#include "ui/library/thumbnail_scheduler.h"
#include "ui/main_window.h"
#include "ui/models/ranking_model.h"
#include "ui/session/clip_actions.h"
#include "ui/session/clip_session.h"
#include "ui/session/clip_view.h"
#include "ui/session/annotation_store.h"
#include "ui/session/playback_controller.h"
#include "ui/views/ranking_view.h"
#ifdef KEYPOSE_HAVE_RENDER
#include "ui/views/keypose_strip.h"
#endif
#include "ui/models/keypose_document.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QAction>
#include <QApplication>
#include <QDirIterator>
#include <QFile>
#include <QHeaderView>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QMenuBar>
#include <QMouseEvent>
#include <QScopeGuard>
#include <QScrollBar>
#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QTableView>
#include <QTemporaryDir>
#include <QTimer>
#include <QToolBar>
#include <QToolButton>
#include <QTreeView>
#include <QUndoStack>
#include <QWheelEvent>
#include <QtTest>
#include <atomic>
#include <memory>
#include <tuple>

using namespace keypose;
using namespace keypose::ui;
using keypose::test::clipsOnDisk;

namespace {

// Copies every file under `from` into `to`, keeping folders.
bool copyTree(const QString& from, const QString& to)
{
    QDirIterator it(from, QDir::Files, QDirIterator::Subdirectories);
    while (it.hasNext()) {
        const QString source = it.next();
        const QString target = QDir(to).filePath(QDir(from).relativeFilePath(source));
        QDir().mkpath(QFileInfo(target).absolutePath());
        if (!QFile::copy(source, target))
            return false;
    }
    return true;
}

bool waitFor(QSignalSpy& spy, int ms)
{
    return QTest::qWaitFor([&] { return !spy.isEmpty(); }, ms);
}

// A small library under `dir`: four real clips (three BVH, one ASF/AMC) copied from `mocap`.
QString smallLibrary(const QTemporaryDir& dir, const QString& mocap)
{
    const QString root = dir.filePath(QStringLiteral("lib"));
    for (const char* rel : {"bvh/07_01.bvh", "bvh/02_01.bvh", "bvh/08_01.bvh",
             "asf-amc/07_02.amc", "asf-amc/07.asf"}) {
        const QString target = QDir(root).filePath(QLatin1String(rel));
        QDir().mkpath(QFileInfo(target).absolutePath());
        if (!QFile::copy(QDir(mocap).filePath(QLatin1String(rel)), target))
            return {};
    }
    return root;
}

// Opens `root` in `w` (shown, not interactive) and waits for its indexing.
bool openIndexed(LibraryWindow& w, const QString& root)
{
    w.setInteractive(false);
    w.resize(1400, 900);
    w.show();
    if (!QTest::qWaitForWindowExposed(&w))
        return false;
    QSignalSpy opened(&w, &LibraryWindow::libraryOpened);
    QSignalSpy indexed(&w, &LibraryWindow::indexingFinished);
    w.openLibrary(root);
    return waitFor(opened, 30000) && waitFor(indexed, 300000);
}

}  // namespace

class TestLibraryWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void browseEditBackAndNext();
    void editKeptOnReopen();
    void badFileShowsUnderProblemsAfterRescan();
    void similarPosesOpenTheClipAtTheFrame();
    void openedClipHasTheTilesKeyposesWithoutAnalysis();
    void undoRedoButtonsKeepTheirText();
    void backToLibraryOnlyFromTheClipPage();
    void problemsOnlyWithNoneSaysSo();
    void filtersFilterTheSimilarPosesPage();
    void pathColumnCanBeWidened();
    void tileSizeZoomsFillsTheRowAndIsRemembered();
    void clipPageHasTheClipWindowsMenus();
    void bothWindowsReachTheSameClipActions();

private:
    bool openAndIndex(LibraryWindow& w);
    QTemporaryDir m_dir;
    QString m_root;
    qint64 m_editedClip = -1;
    int m_editedCount = -1;
};

void TestLibraryWindow::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", probe);
    QStandardPaths::setTestModeEnabled(true);
    QSettings().remove(QStringLiteral("library/tileSize"));  // every test starts at the default
    QVERIFY(m_dir.isValid());
    m_root = m_dir.filePath(QStringLiteral("mocap"));
    QVERIFY(copyTree(keypose::test::mocapDir(), m_root));
}

bool TestLibraryWindow::openAndIndex(LibraryWindow& w)
{
    QSignalSpy opened(&w, &LibraryWindow::libraryOpened);
    QSignalSpy indexed(&w, &LibraryWindow::indexingFinished);
    w.openLibrary(m_root);
    return waitFor(opened, 30000) && waitFor(indexed, 300000);
}

void TestLibraryWindow::browseEditBackAndNext()
{
    LibraryWindow w;
    w.setInteractive(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openAndIndex(w));

    // Every clip on disk is a tile, none with a problem, each analysed.
    const QStringList files = clipsOnDisk(m_root);
    QVERIFY(files.size() >= 30);
    QCOMPARE(w.model()->rowCount(), files.size());
    QCOMPARE(w.filterModel()->rowCount(), files.size());
    QStringList shown;
    for (const library::ClipRow& c : w.model()->clips()) {
        shown << QString::fromStdString(c.relPath);
        QVERIFY2(c.problem.empty(), c.problem.c_str());
        QVERIFY(c.analysed);
    }
    shown.sort();
    QCOMPARE(shown, files);
    QVERIFY(!w.grid()->visibleRows().empty());

    // A tile's keyposes are the engine's for that clip (read and analysed here directly).
    const library::ClipRow* walk = nullptr;
    for (const library::ClipRow& c : w.model()->clips())
        if (c.relPath == "bvh/07_01.bvh")
            walk = &c;
    QVERIFY(walk);
    const Clip clip = loadClip(QDir(m_root).filePath(QStringLiteral("bvh/07_01.bvh")).toStdString());
    QCOMPARE(walk->keyposes, analyze(clip).keyposes);

    // Thumbnails of the visible tiles arrive (rendered off the UI thread) and are cached.
    const int firstRow = w.grid()->visibleRows().front();
    const library::ClipRow* first = w.filterModel()->clipAt(firstRow);
    QVERIFY(first && !first->keyposes.empty());
    const ThumbnailKey key {first->id, first->keyposes.front()};
    QVERIFY(QTest::qWaitFor([&] { return w.thumbnails()->find(key) != nullptr; }, 60000));
    QVERIFY(w.thumbnails()->available());
    const auto png = w.library()->thumbnails().thumbnail(key.clip, key.frame, 160);
    QVERIFY(png.has_value());
    QImage stored;
    QVERIFY(stored.loadFromData(png->data(), int(png->size()), "PNG"));
    QCOMPARE(stored.size(), QSize(160, 160));
    // Not a blank placeholder: the pose covers pixels unlike the background (the corner).
    const int background = qGray(stored.pixel(0, 0));
    int drawn = 0;
    for (int y = 0; y < stored.height(); ++y)
        for (int x = 0; x < stored.width(); ++x)
            drawn += std::abs(qGray(stored.pixel(x, y)) - background) > 40;
    QVERIFY(drawn > 100);

    // Moving the mouse across a tile steps through its keyposes, each once, in time order.
    {
        const library::ClipRow* tileClip = w.filterModel()->clipAt(firstRow);
        const QRect r = w.grid()->visualRect(w.filterModel()->index(firstRow, 0));
        std::vector<int> seen;
        for (int x = r.left() + 1; x < r.right(); x += 3) {
            // Sent directly: QTest::mouseMove goes through the X server and arrives late.
            const QPoint at(x, r.center().y());
            QMouseEvent move(QEvent::MouseMove, at, w.grid()->viewport()->mapToGlobal(at),
                             Qt::NoButton, Qt::NoButton, Qt::NoModifier);
            QApplication::sendEvent(w.grid()->viewport(), &move);
            const int f = w.grid()->highlightedFrame(firstRow);
            if (f >= 0 && (seen.empty() || seen.back() != f))
                seen.push_back(f);
        }
        QCOMPARE(seen, tileClip->keyposes);
    }

    // Thumbnails are asked for the visible tiles first, then the pages after them.
    {
        QScrollBar* bar = w.grid()->verticalScrollBar();
        w.grid()->hoverAt(-1, 0);
        bar->setValue(bar->maximum() / 3);
        w.grid()->requestThumbnailsNow();
        const std::vector<int> visible = w.grid()->visibleRows();
        QVERIFY(!visible.empty() && visible.front() > 0);
        const std::vector<ThumbnailKey>& asked = w.grid()->lastRequest();
        std::vector<int> rowsAsked;
        for (const ThumbnailKey& k : asked) {
            const int row = w.filterModel()->indexOfId(k.clip).row();
            if (rowsAsked.empty() || rowsAsked.back() != row)
                rowsAsked.push_back(row);
        }
        // Visible rows that still lack a thumbnail come first, in order, then later rows.
        size_t i = 0;
        while (i < rowsAsked.size() && std::find(visible.begin(), visible.end(), rowsAsked[i])
                                           != visible.end())
            ++i;
        QVERIFY(i < rowsAsked.size());
        QVERIFY(rowsAsked[i] > visible.back());
        bar->setValue(0);
    }

    // Filter by text: exactly the files whose path contains "07_".
    LibraryFilter f;
    f.text = QStringLiteral("07_");
    w.setFilter(f);
    QCOMPARE(w.filterModel()->rowCount(), int(files.filter(QStringLiteral("07_")).size()));

    // Open the first shown clip with Enter.
    const QModelIndex index = w.filterModel()->index(0, 0);
    const qint64 id = w.filterModel()->idAt(0);
    const library::ClipRow before = *w.model()->clipById(id);
    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    w.grid()->setFocus();
    w.grid()->setCurrentIndex(index);
    QTest::keyClick(w.grid(), Qt::Key_Return);
    QVERIFY(waitFor(clipOpened, 60000));
    QCOMPARE(clipOpened.takeFirst().at(0).toLongLong(), id);
    QVERIFY(w.isShowingClip());
    QVERIFY(w.clipDocument()->annotations()->clipPath().endsWith(QString::fromStdString(before.relPath)));
    QCOMPARE(w.clipDocument()->document()->keyposes(), before.keyposes);

    // Edit: a keypose at a frame between two of them.
    QVERIFY(before.keyposes.size() >= 2);
    const int frame = (before.keyposes[0] + before.keyposes[1]) / 2;
    QSignalSpy stored2(&w, &LibraryWindow::editsStored);
    w.clipDocument()->playback()->seekFrame(frame);
    w.clipView()->addKeyposeAtCurrentFrame();
    QVERIFY(waitFor(stored2, 10000));
    QCOMPARE(w.library()->edits(id).overrides.count(frame), size_t(1));
    // The library database is the one place: no sidecar beside the clip.
    QVERIFY(!QFileInfo::exists(
        w.clipDocument()->annotations()->clipPath() + QStringLiteral(".keypose.json")));

    // Back: the library again, the tile's count one more, marked edited, and still selected.
    QAction* back = w.findChild<QAction*>(QStringLiteral("actionBackToLibrary"));
    QVERIFY(back);
    back->trigger();
    QVERIFY(!w.isShowingClip());
    const QModelIndex tile = w.filterModel()->indexOfId(id);
    QCOMPARE(tile.data(LibraryModel::KeyposeCountRole).toInt(), int(before.keyposes.size()) + 1);
    QVERIFY(tile.data(LibraryModel::EditedRole).toBool());
    QCOMPARE(w.grid()->currentIndex().row(), tile.row());
    m_editedClip = id;
    m_editedCount = int(before.keyposes.size()) + 1;

    // Next clip walks the shown order (sorted by path, filtered by "07_").
    w.openClip(id);
    QVERIFY(waitFor(clipOpened, 60000));
    clipOpened.clear();
    const qint64 expectedNext = w.filterModel()->idAt(tile.row() + 1);
    QVERIFY(expectedNext >= 0);
    QAction* next = w.findChild<QAction*>(QStringLiteral("actionNextClip"));
    QVERIFY(next && next->isEnabled());
    next->trigger();
    QVERIFY(waitFor(clipOpened, 60000));
    QCOMPARE(w.currentClip(), expectedNext);
    QVERIFY(w.clipDocument()->annotations()->clipPath().endsWith(
        QString::fromStdString(w.model()->clipById(expectedNext)->relPath)));
    QAction* previous = w.findChild<QAction*>(QStringLiteral("actionPreviousClip"));
    clipOpened.clear();
    previous->trigger();
    QVERIFY(waitFor(clipOpened, 60000));
    QCOMPARE(w.currentClip(), id);
    // The edit is there when the clip comes back.
    QCOMPARE(int(w.clipDocument()->document()->keyposes().size()), m_editedCount);
    back->trigger();
}

void TestLibraryWindow::editKeptOnReopen()
{
    QVERIFY(m_editedClip >= 0);
    // A second path: the library database itself, opened afresh.
    auto lib = library::Library::open(m_root.toStdString());
    const auto row = lib->clip(m_editedClip);
    QVERIFY(row.has_value());
    QVERIFY(row->edited);
    QCOMPARE(int(row->keyposes.size()), m_editedCount);
    lib.reset();
    // And the window shows it on re-open, before indexing anything.
    LibraryWindow w;
    w.setInteractive(false);
    w.setAutoIndex(false);
    QSignalSpy opened(&w, &LibraryWindow::libraryOpened);
    w.openLibrary(m_root);
    QVERIFY(waitFor(opened, 30000));
    const library::ClipRow* shown = w.model()->clipById(m_editedClip);
    QVERIFY(shown);
    QVERIFY(shown->edited);
    QCOMPARE(int(shown->keyposes.size()), m_editedCount);
}

void TestLibraryWindow::badFileShowsUnderProblemsAfterRescan()
{
    LibraryWindow w;
    w.setInteractive(false);
    QVERIFY(openAndIndex(w));
    const int before = w.model()->rowCount();
    QFile bad(QDir(m_root).filePath(QStringLiteral("bvh/zz_broken.bvh")));
    QVERIFY(bad.open(QIODevice::WriteOnly));
    bad.write("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n");
    bad.close();
    QSignalSpy indexed(&w, &LibraryWindow::indexingFinished);
    w.rescan();
    QVERIFY(waitFor(indexed, 120000));
    QCOMPARE(w.model()->rowCount(), before + 1);
    LibraryFilter f;
    f.problemsOnly = true;
    w.setFilter(f);
    QCOMPARE(w.filterModel()->rowCount(), 1);
    const QModelIndex problem = w.filterModel()->index(0, LibraryModel::ProblemsColumn);
    QVERIFY(problem.data().toString().contains(QStringLiteral("zz_broken.bvh")));
    QVERIFY(problem.data().toString().contains(QStringLiteral("error")));
    QFile::remove(bad.fileName());
}

void TestLibraryWindow::similarPosesOpenTheClipAtTheFrame()
{
    LibraryWindow w;
    w.setInteractive(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(openAndIndex(w));
    const library::ClipRow* walk = nullptr;
    for (const library::ClipRow& c : w.model()->clips())
        if (c.relPath == "bvh/07_01.bvh")
            walk = &c;
    QVERIFY(walk && walk->keyposes.size() >= 2);
    const qint64 id = walk->id;
    const int frame = walk->keyposes[1];
    w.findSimilar(id, frame, false);
    SimilarModel* results = w.similarView()->resultModel();
    QVERIFY(results->rowCount() > 1);
    // The pose itself ranks first, at distance ~0; the rest in distance order.
    QCOMPARE(results->index(0).data(SimilarModel::ClipIdRole).toLongLong(), id);
    QCOMPARE(results->index(0).data(SimilarModel::FrameRole).toInt(), frame);
    for (int r = 1; r < results->rowCount(); ++r)
        QVERIFY(results->index(r - 1).data(SimilarModel::DistanceRole).toDouble()
                <= results->index(r).data(SimilarModel::DistanceRole).toDouble());
    // A click on the second result opens that clip at that frame.
    const QModelIndex second = results->index(1);
    const qint64 otherClip = second.data(SimilarModel::ClipIdRole).toLongLong();
    const int otherFrame = second.data(SimilarModel::FrameRole).toInt();
    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    QTest::qWait(50);
    const QRect r = w.similarView()->visualRect(second);
    QTest::mouseClick(w.similarView()->viewport(), Qt::LeftButton, {}, r.center());
    QVERIFY(waitFor(clipOpened, 60000));
    QCOMPARE(w.currentClip(), otherClip);
    QCOMPARE(w.clipDocument()->playback()->frame(), otherFrame);

    // In the clip view, a keypose's menu (strip and ranking) searches from that keypose.
    const std::vector<int> keys = w.clipDocument()->document()->keyposes();
    QVERIFY(keys.size() >= 2);
    const int key = keys.back();
    // The real context menus: the popup that opens carries the search (closed by a timer).
    auto popupTexts = [] {
        auto texts = std::make_shared<QStringList>();
        QTimer::singleShot(300, [texts] {
            if (QWidget* popup = QApplication::activePopupWidget()) {
                for (QAction* a : popup->actions())
                    *texts << a->text();
                popup->close();
            }
        });
        return texts;
    };
#ifdef KEYPOSE_HAVE_RENDER
    auto* strip = qobject_cast<KeyposeStrip*>(w.clipView()->stripWidget());
    QVERIFY(strip);
    strip->scrollToFrame(keys.front());
    QTest::qWait(50);
    const QRect cell = strip->cellRectOf(keys.front());
    QVERIFY(!cell.isEmpty());
    QCOMPARE(strip->frameAt(cell.center()), keys.front());
    auto stripTexts = popupTexts();
    QContextMenuEvent stripEvent(QContextMenuEvent::Mouse, cell.center(), strip->mapToGlobal(cell.center()));
    QApplication::sendEvent(strip, &stripEvent);
    QVERIFY2(stripTexts->contains(tr("Find Similar Poses to Frame %1").arg(keys.front())),
             qPrintable(stripTexts->join(QStringLiteral(" | "))));
#endif
    RankingView* ranking = w.clipView()->rankingView();
    const QRect row = ranking->visualRect(ranking->model()->index(0, 0));
    const int rowFrame = ranking->model()->index(0, 0).data(RankingModel::FrameRole).toInt();
    auto rankingTexts = popupTexts();
    emit ranking->customContextMenuRequested(row.center());
    QVERIFY2(rankingTexts->contains(tr("Find Similar Poses to Frame %1").arg(rowFrame)),
             qPrintable(rankingTexts->join(QStringLiteral(" | "))));
    // Chosen from the menu, it ranks every keypose against that one: itself first.
    {
        std::unique_ptr<QMenu> menu(w.clipView()->frameMenu(key, nullptr));
        QAction* find = menu->findChild<QAction*>(QStringLiteral("actionFindSimilarToFrame"));
        QVERIFY(find);
        find->trigger();
    }
    QCOMPARE(results->index(0).data(SimilarModel::ClipIdRole).toLongLong(), otherClip);
    QCOMPARE(results->index(0).data(SimilarModel::FrameRole).toInt(), key);
}

// Issue 15: a library indexed with other parameters than the defaults opens each clip with the
// library's parameters and its cached analysis — the tile's keyposes, found independently here
// with those parameters, and no analyze() call (an injected analyser counts them). Then a
// re-analysis from the clip view with the defaults runs the analyser once and shows theirs.
void TestLibraryWindow::openedClipHasTheTilesKeyposesWithoutAnalysis()
{
    // A small library of real clips (BVH and ASF/AMC), parameters set before it is indexed.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    {
        auto lib = library::Library::open(root.toStdString());
        lib->settings().changeLibraryParams({{"k", "2.5"}, {"fc", "6"}});
    }
    Params params;
    params.set("k", "2.5");
    params.set("fc", "6");

    LibraryWindow w;
    std::atomic<int> calls {0};
    w.clipDocument()->session()->setAnalyser(
        [&calls](const Clip& clip, const Params& p, const AnalyzeControl& control) {
            ++calls;
            return analyze(clip, p, control);
        });
    QVERIFY(openIndexed(w, root));
    QCOMPARE(w.model()->rowCount(), 4);

    int differFromDefaults = 0;
    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    const std::vector<library::ClipRow> rows = w.model()->clips(); // a copy: opening updates them
    for (const library::ClipRow& row : rows) {
        const std::string path = QDir(root).filePath(QString::fromStdString(row.relPath))
                                     .toStdString();
        const Clip clip = loadClip(path);
        const std::vector<int> expected = analyze(clip, params).keyposes;
        differFromDefaults += analyze(clip).keyposes != expected;
        QCOMPARE(row.keyposes, expected); // the tile: the library's parameters

        clipOpened.clear();
        calls = 0;
        w.openClip(row.id);
        QVERIFY(waitFor(clipOpened, 60000));
        QCOMPARE(calls.load(), 0); // the cached analysis, not a new one
        QCOMPARE(w.clipDocument()->document()->keyposes(), expected);
        QCOMPARE(w.clipDocument()->session()->params().k, 2.5);
        QCOMPARE(w.clipDocument()->session()->params().fc, 6.0);
        QCOMPARE(w.model()->clipById(row.id)->keyposes, expected);
    }
    // The parameters matter for these clips: the test would see the defaults' result.
    QVERIFY(differFromDefaults >= 2);

    // Re-analysing with other parameters from the clip view still analyses.
    const qint64 last = w.currentClip();
    const std::string lastPath = QDir(root)
        .filePath(QString::fromStdString(w.model()->clipById(last)->relPath)).toStdString();
    QSignalSpy reanalysed(w.clipDocument()->session(), &ClipSession::reanalysed);
    calls = 0;
    w.clipDocument()->session()->setParams(Params {});
    QVERIFY(waitFor(reanalysed, 60000));
    QCOMPARE(calls.load(), 1);
    QCOMPARE(w.clipDocument()->document()->keyposes(), analyze(loadClip(lastPath)).keyposes);
}

// Issue 15: the Undo / Redo buttons carried the command's whole text, so the clip page's
// toolbar jumped after each edit. Their text stays "Undo" / "Redo", the same width; the
// command is in the tooltip.
void TestLibraryWindow::undoRedoButtonsKeepTheirText()
{
    QTemporaryDir dir;
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    LibraryWindow w;
    QVERIFY(openIndexed(w, root));
    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    w.openClip(w.model()->clips().front().id);
    QVERIFY(waitFor(clipOpened, 60000));
    auto* bar = w.findChild<QToolBar*>(QStringLiteral("clipNavigation"));
    QVERIFY(bar);
    QAction* undo = w.findChild<QAction*>(QStringLiteral("actionUndo"));
    QAction* redo = w.findChild<QAction*>(QStringLiteral("actionRedo"));
    QVERIFY(undo && redo);
    auto* undoButton = qobject_cast<QToolButton*>(bar->widgetForAction(undo));
    auto* redoButton = qobject_cast<QToolButton*>(bar->widgetForAction(redo));
    QVERIFY(undoButton && redoButton);
    const int undoWidth = undoButton->sizeHint().width();
    const int redoWidth = redoButton->sizeHint().width();

    KeyposeDocument* doc = w.clipDocument()->document();
    QVERIFY(doc->keyposes().size() >= 2);
    w.clipDocument()->playback()->seekFrame((doc->keyposes()[0] + doc->keyposes()[1]) / 2);
    w.clipView()->addKeyposeAtCurrentFrame();
    QUndoStack* stack = doc->undoStack();
    QVERIFY(!stack->undoText().isEmpty());
    QCOMPARE(undoButton->text(), QStringLiteral("Undo"));
    QCOMPARE(undoButton->sizeHint().width(), undoWidth);
    QVERIFY2(undoButton->toolTip().contains(stack->undoText()), qPrintable(undoButton->toolTip()));
    stack->undo();
    QVERIFY(!stack->redoText().isEmpty());
    QCOMPARE(redoButton->text(), QStringLiteral("Redo"));
    QCOMPARE(redoButton->sizeHint().width(), redoWidth);
    QVERIFY2(redoButton->toolTip().contains(stack->redoText()), qPrintable(redoButton->toolTip()));
    // The menu entry still names the command.
    QVERIFY(redo->text().contains(stack->redoText()));
}

// Issue 15: Back to Library was enabled on the library page itself.
void TestLibraryWindow::backToLibraryOnlyFromTheClipPage()
{
    QTemporaryDir dir;
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    LibraryWindow w;
    QVERIFY(openIndexed(w, root));
    QAction* back = w.findChild<QAction*>(QStringLiteral("actionBackToLibrary"));
    QVERIFY(back);
    QVERIFY(!w.isShowingClip());
    QVERIFY(!back->isEnabled());
    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    w.openClip(w.model()->clips().front().id);
    QVERIFY(waitFor(clipOpened, 60000));
    QVERIFY(w.isShowingClip());
    QVERIFY(back->isEnabled());
    back->trigger();
    QVERIFY(!w.isShowingClip());
    QVERIFY(!back->isEnabled());
}

// Issue 15: "Problems" with no problem in the library showed a blank table and no message.
void TestLibraryWindow::problemsOnlyWithNoneSaysSo()
{
    QTemporaryDir dir;
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    LibraryWindow w;
    QVERIFY(openIndexed(w, root));
    for (const library::ClipRow& c : w.model()->clips())
        QVERIFY2(c.problem.empty() && !c.missing, c.relPath.c_str()); // real clips: all read
    auto* note = w.findChild<QLabel*>(QStringLiteral("libraryEmptyNote"));
    QVERIFY(note);
    QVERIFY(!note->isVisible());
    LibraryFilter f;
    f.problemsOnly = true;
    w.setFilter(f);
    QCOMPARE(w.filterModel()->rowCount(), 0);
    QVERIFY(note->isVisible());
    QVERIFY2(note->text().contains(QStringLiteral("problem")), qPrintable(note->text()));
    for (bool table : {false, true}) { // the same in both views
        w.setGridMode(!table);
        QVERIFY(note->isVisible());
    }
    // A text filter that matches nothing says that instead; clearing the filters hides it.
    f.problemsOnly = false;
    f.text = QStringLiteral("no-such-clip");
    w.setFilter(f);
    QVERIFY(note->isVisible());
    QVERIFY2(note->text().contains(QStringLiteral("filter")), qPrintable(note->text()));
    w.setFilter(LibraryFilter {});
    QVERIFY(!note->isVisible());
}

// Issue 15: the filter bar stayed active on the Similar Poses page and changed its count
// without filtering the results. Issue 17: it filters them (the search re-run); only the sort,
// which the results do not follow (they are by distance), is off there.
void TestLibraryWindow::filtersFilterTheSimilarPosesPage()
{
    QTemporaryDir dir;
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    LibraryWindow w;
    QVERIFY(openIndexed(w, root));
    auto* text = w.findChild<QLineEdit*>(QStringLiteral("libraryFilterText"));
    auto* tree = w.findChild<QTreeView*>(QStringLiteral("libraryFolders"));
    QVERIFY(text && tree);
    QVERIFY(text->isEnabled() && tree->isEnabled());
    const library::ClipRow& c = w.model()->clips().front();
    QVERIFY(!c.keyposes.empty());
    w.findSimilar(c.id, c.keyposes.front(), false);
    auto* similar = w.findChild<SimilarView*>();
    QVERIFY(similar && similar->isVisible());
    QVERIFY(text->isEnabled() && tree->isEnabled());
    const QString name = QFileInfo(QString::fromStdString(c.relPath)).fileName();
    text->setText(name); // only the query's clip passes
    const auto& results = similar->resultModel()->results();
    QVERIFY(!results.empty());
    for (const auto& r : results)
        QCOMPARE(r.match.clip, c.id);
    text->clear();
    w.setGridMode(true); // "◀ Clips"
    QVERIFY(text->isEnabled() && tree->isEnabled());
}

// Issue 15: the table's Path column stretched, elided to "bvh-other/…" and could not be
// widened. It is widened by hand and elides in the middle, keeping the file name.
void TestLibraryWindow::pathColumnCanBeWidened()
{
    QTemporaryDir dir;
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    LibraryWindow w;
    QVERIFY(openIndexed(w, root));
    w.setGridMode(false);
    auto* table = w.findChild<QTableView*>(QStringLiteral("libraryTable"));
    QVERIFY(table);
    QHeaderView* header = table->horizontalHeader();
    const int before = header->sectionSize(LibraryModel::PathColumn);
    header->resizeSection(LibraryModel::PathColumn, before + 150);
    QCOMPARE(header->sectionSize(LibraryModel::PathColumn), before + 150);
    QCOMPARE(table->textElideMode(), Qt::ElideMiddle);
}

// Issue 17: the tile size follows Ctrl+= / Ctrl+− / Ctrl+wheel and the status bar's slider, is
// remembered, tiles fill the row (today: 4 fixed columns and an empty band), and a tile with
// more keyposes than its strip shows says "+N".
void TestLibraryWindow::tileSizeZoomsFillsTheRowAndIsRemembered()
{
    // The other tests (and the next run) start at the default size, even if this one fails.
    const auto reset = qScopeGuard([] { QSettings().remove(QStringLiteral("library/tileSize")); });
    auto w = std::make_unique<LibraryWindow>();
    w->setInteractive(false);
    w->resize(1400, 900);
    w->show();
    QVERIFY(QTest::qWaitForWindowExposed(w.get()));
    QVERIFY(openAndIndex(*w));  // every shared clip: rows enough to wrap at every size
    LibraryGridView* grid = w->grid();
    grid->setThumbSize(TileLayout::kDefaultThumb);
    QCOMPARE(grid->thumbSize(), 76);

    // The row is filled: the tiles laid out in the first row leave less than one more tile's
    // width, and less than a pixel per column besides the scroll bar (the 4 fixed columns left
    // a band of 300 px at this width).
    const int bar = grid->verticalScrollBar()->sizeHint().width();
    for (int thumb : TileLayout::kThumbSizes) {
        grid->setThumbSize(thumb);
        QApplication::processEvents();
        QCOMPARE(grid->thumbSize(), thumb);
        QCOMPARE(grid->gridSize(), grid->tileLayout().cell());
        const int top = grid->visualRect(grid->model()->index(0, 0)).top();
        int columns = 0;
        while (columns < grid->model()->rowCount()
               && grid->visualRect(grid->model()->index(columns, 0)).top() == top)
            ++columns;
        QVERIFY(columns < grid->model()->rowCount());  // it wraps
        const int cell = grid->gridSize().width();
        const int left = grid->viewport()->width() - columns * cell;
        QVERIFY2(left >= 0 && left < cell && left <= columns + 1 + (grid->verticalScrollBar()->isVisible() ? 0 : bar),
                 qPrintable(QStringLiteral("thumb %1: %2 columns, %3 px left").arg(thumb).arg(columns).arg(left)));
        // As many thumbnails as the tile's width holds (hand formula: padding 4, gap 2).
        QCOMPARE(grid->tileLayout().stripCount(), (grid->tileLayout().width - 8 + 2) / (thumb + 2));
    }
    grid->setThumbSize(TileLayout::kDefaultThumb);

    // Ctrl+= and the slider agree; the scheduler makes thumbnails of the new size.
    QAction* larger = w->findChild<QAction*>(QStringLiteral("actionLargerTiles"));
    QAction* smaller = w->findChild<QAction*>(QStringLiteral("actionSmallerTiles"));
    QVERIFY(larger && smaller);
    QVERIFY(larger->shortcuts().contains(QKeySequence(Qt::CTRL | Qt::Key_Equal)));
    QCOMPARE(smaller->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_Minus));
    const QSize before = grid->gridSize();
    larger->trigger();
    QCOMPARE(grid->thumbSize(), 96);
    QVERIFY(grid->gridSize().height() > before.height());
    QCOMPARE(w->tileSizeSlider()->value(), TileLayout::sizeIndex(96));
    QCOMPARE(w->thumbnails()->displaySize(), QSize(96, 96));
    // Ctrl+wheel, one notch up then two down.
    auto wheel = [&](int delta) {
        const QPoint at = grid->viewport()->rect().center();
        QWheelEvent e(at, grid->viewport()->mapToGlobal(at), QPoint(), QPoint(0, delta),
                      Qt::NoButton, Qt::ControlModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(grid->viewport(), &e);
    };
    wheel(120);
    QCOMPARE(grid->thumbSize(), 128);
    wheel(-240);
    QCOMPARE(grid->thumbSize(), 76);
    w->tileSizeSlider()->setValue(TileLayout::sizeIndex(160));
    QCOMPARE(grid->thumbSize(), 160);

    // The visible tiles' thumbnails arrive at the new size (drawn 160 px: rendered at 320 on a
    // 2x screen, 160 on 1x).
    const library::ClipRow* c = w->filterModel()->clipAt(0);
    QVERIFY(c && !c->keyposes.empty());
    QVERIFY(QTest::qWaitFor([&] { return w->thumbnails()->find({c->id, c->keyposes[0]}); },
                            120000));
    const QPixmap* p = w->thumbnails()->find({c->id, c->keyposes[0]});
    QCOMPARE((QSizeF(p->size()) / p->devicePixelRatio()).toSize(), QSize(160, 160));

    // "+N": the keyposes beyond the strip, at the largest size (the strip's length by hand from
    // the tile's width, above). The shared clips' tiles have their own keyposes; one is given 9
    // (as an edit would).
    grid->setThumbSize(200);
    const int shown = (grid->tileLayout().width - 8 + 2) / (200 + 2);
    QVERIFY(shown >= 3 && shown < 9);
    const qint64 id = w->filterModel()->clipAt(0)->id;
    w->model()->setKeyposes(id, {5, 10, 15, 20, 25, 30, 35, 40, 45}, true);
    const int row = w->filterModel()->indexOfId(id).row();
    QCOMPARE(grid->hiddenKeyposes(row), 9 - shown);
    QCOMPARE(int(grid->stripFramesAt(row).size()), shown);
    for (int r = 0; r < w->filterModel()->rowCount(); ++r)
        if (r != row)
            QCOMPARE(grid->hiddenKeyposes(r),
                     std::max(0, int(w->filterModel()->clipAt(r)->keyposes.size()) - shown));

    // Remembered: a new window opens with the last size.
    w.reset();
    LibraryWindow again;
    QCOMPARE(again.grid()->thumbSize(), 200);
    QCOMPARE(again.tileSizeSlider()->value(), TileLayout::sizeIndex(200));
}

// Issue 15: opened from the library, a clip had no Edit or Playback menu and the View menu was the
// library's. On the clip page the clip window's Edit, View and Playback menus show (the same
// actions as the clip view's keys), and Clip holds Info and Re-analyse; on the library page they
// are hidden again.
void TestLibraryWindow::clipPageHasTheClipWindowsMenus()
{
    QTemporaryDir dir;
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    LibraryWindow w;
    QVERIFY(openIndexed(w, root));
    auto shown = [&] {
        QStringList titles;
        for (QAction* a : w.menuBar()->actions())
            if (a->isVisible())
                titles << a->text().remove(QLatin1Char('&'));
        return titles;
    };
    auto* libraryView = w.findChild<QMenu*>(QStringLiteral("menuLibraryView"));
    auto* clipView = w.findChild<QMenu*>(QStringLiteral("menuClipView"));
    auto* clipEdit = w.findChild<QMenu*>(QStringLiteral("menuClipEdit"));
    auto* playback = w.findChild<QMenu*>(QStringLiteral("menuClipPlayback"));
    QVERIFY(libraryView && clipView && clipEdit && playback);
    QVERIFY2(!shown().contains(QStringLiteral("Edit")) && !shown().contains(QStringLiteral("Playback")),
             qPrintable(shown().join(QLatin1Char(' '))));
    QVERIFY(libraryView->menuAction()->isVisible());

    QSignalSpy clipOpened(&w, &LibraryWindow::clipOpened);
    w.openClip(w.model()->clips().front().id);
    QVERIFY(waitFor(clipOpened, 60000));
    const QStringList onClip = shown();
    for (const char* title : {"File", "Edit", "View", "Clip", "Playback", "Help"})
        QVERIFY2(onClip.contains(QLatin1String(title)), qPrintable(onClip.join(QLatin1Char(' '))));
    QCOMPARE(onClip.count(QStringLiteral("View")), 1);  // the clip's, not the library's
    QVERIFY(!libraryView->menuAction()->isVisible() && clipView->menuAction()->isVisible());
    ClipActions* a = w.clipView()->clipActions();
    QVERIFY(clipEdit->actions().contains(a->undo));
    QVERIFY(clipView->actions().contains(a->errorCurve));
    QVERIFY(playback->actions().contains(a->play));
    QVERIFY(a->info->isVisible());
    // The menu's Undo is the document's: an edit made through it is undone through it.
    const std::vector<int> before = w.clipDocument()->document()->keyposes();
    QVERIFY(!before.empty());
    w.clipDocument()->playback()->seekFrame(before.front());
    a->toggle->trigger();
    QVERIFY(w.clipDocument()->document()->keyposes() != before);
    QVERIFY(a->undo->isEnabled());
    a->undo->trigger();
    QCOMPARE(w.clipDocument()->document()->keyposes(), before);

    w.findChild<QAction*>(QStringLiteral("actionBackToLibrary"))->trigger();
    QVERIFY(!w.isShowingClip());
    QVERIFY(!shown().contains(QStringLiteral("Playback")));
    QVERIFY(libraryView->menuAction()->isVisible() && !clipView->menuAction()->isVisible());
}

namespace {

// What a window offers of one set of clip actions, by object name: the actions reachable from
// its menu bar (through every submenu), those on its toolbars, and the key sequences that
// trigger them (an action with shortcuts, added to a widget of the window or one of its menus).
struct Offered {
    QSet<QString> menus, toolbars;
    QMap<QString, QStringList> shortcuts;
};

void walkMenu(QMenu* menu, const QSet<QAction*>& clip, QSet<QString>& out)
{
    for (QAction* a : menu->actions()) {
        if (a->menu())
            walkMenu(a->menu(), clip, out);
        else if (clip.contains(a) && a->isVisible())
            out.insert(a->objectName());
    }
}

Offered offered(QMainWindow& window, const QSet<QAction*>& clip)
{
    Offered o;
    for (QAction* top : window.menuBar()->actions())
        if (top->menu() && top->isVisible())
            walkMenu(top->menu(), clip, o.menus);
    for (QToolBar* bar : window.findChildren<QToolBar*>())
        if (bar->isVisible())
            for (QAction* a : bar->actions())
                if (clip.contains(a) && bar->widgetForAction(a)
                    && bar->widgetForAction(a)->isVisible())
                    o.toolbars.insert(a->objectName());
    QList<QWidget*> widgets = window.findChildren<QWidget*>();
    widgets << &window;
    for (QWidget* w : widgets)
        for (QAction* a : w->actions())
            if (clip.contains(a) && !a->shortcuts().isEmpty()) {
                QStringList keys;
                for (const QKeySequence& k : a->shortcuts())
                    keys << k.toString();
                o.shortcuts[a->objectName()] = keys;
            }
    return o;
}

// The clip actions of one ClipActions, independently of the menus: every action the clip view
// owns (ClipActions makes them as the view's children, object names "action<Name>").
QSet<QAction*> clipActionsOf(ClipView* view)
{
    QSet<QAction*> out;
    for (QAction* a : view->findChildren<QAction*>(Qt::FindDirectChildrenOnly))
        if (a->objectName().startsWith(QLatin1String("action")))
            out.insert(a);
    return out;
}

QStringList sorted(const QSet<QString>& set)
{
    QStringList list(set.begin(), set.end());
    list.sort();
    return list;
}

} // namespace

// Issue 15, one window shell: the library's clip page and the standalone clip window offer the
// same clip actions — in their menus, on their toolbars (the library's bar adds its own and the
// edit buttons) and by the same keys — and the same status indicators; the title names the clip.
void TestLibraryWindow::bothWindowsReachTheSameClipActions()
{
    QTemporaryDir dir;
    const QString root = smallLibrary(dir, m_root);
    QVERIFY(!root.isEmpty());
    LibraryWindow library;
    QVERIFY(openIndexed(library, root));
    QSignalSpy clipOpened(&library, &LibraryWindow::clipOpened);
    const library::ClipRow row = library.model()->clips().front();
    library.openClip(row.id);
    QVERIFY(waitFor(clipOpened, 60000));

    MainWindow standalone;
    standalone.setInteractive(false);
    standalone.resize(1400, 900);
    standalone.show();
    QVERIFY(QTest::qWaitForWindowExposed(&standalone));
    QSignalSpy ready(&standalone, &MainWindow::clipReady);
    standalone.openClip(QDir(root).filePath(QString::fromStdString(row.relPath)));
    QVERIFY(waitFor(ready, 60000));

    const QSet<QAction*> libraryClip = clipActionsOf(library.clipView());
    const QSet<QAction*> standaloneClip = clipActionsOf(standalone.clipView());
    QSet<QString> names;
    for (QAction* a : standaloneClip)
        names.insert(a->objectName());
    // ClipActions has 33 (file 3, edit 8, view 9, clip 3, playback 10).
    QVERIFY2(names.size() >= 33, qPrintable(sorted(names).join(QLatin1Char(' '))));
    for (QAction* a : libraryClip)
        QVERIFY2(names.contains(a->objectName()), qPrintable(a->objectName()));
    QCOMPARE(libraryClip.size(), standaloneClip.size());

    const Offered inLibrary = offered(library, libraryClip);
    const Offered inStandalone = offered(standalone, standaloneClip);
    // Every clip action is in a menu of each window (the notes entry is the library's: it is
    // off, but shown, in the standalone window).
    QCOMPARE(sorted(inStandalone.menus), sorted(names));
    QCOMPARE(sorted(inLibrary.menus), sorted(names));
    // The standalone toolbar's clip controls are all on the clip page's bar.
    for (const QString& name : inStandalone.toolbars)
        QVERIFY2(inLibrary.toolbars.contains(name), qPrintable(name));
    QVERIFY(inStandalone.toolbars.contains(QStringLiteral("actionPlay")));
    // The same keys for the same actions.
    QCOMPARE(inLibrary.shortcuts.keys(), inStandalone.shortcuts.keys());
    for (auto it = inStandalone.shortcuts.cbegin(); it != inStandalone.shortcuts.cend(); ++it)
        QCOMPARE(inLibrary.shortcuts.value(it.key()), it.value());
    QVERIFY(inStandalone.shortcuts.contains(QStringLiteral("actionSettings")));
    QVERIFY(inStandalone.shortcuts.contains(QStringLiteral("actionExport")));

    // The status indicators and toolbar controls of the standalone window, on the clip page.
    for (const char* name : { "jobProgress", "cancelJob", "exportProgress", "cancelExport",
             "frameReadout", "clipWarnings", "playbackSpeed", "clipInfo" }) {
        QVERIFY2(standalone.findChild<QWidget*>(QLatin1String(name)), name);
        QVERIFY2(library.findChild<QWidget*>(QLatin1String(name)), name);
    }
    auto* readout = library.findChild<QLabel*>(QStringLiteral("frameReadout"));
    QVERIFY(readout->isVisible() && readout->text().startsWith(QStringLiteral("frame ")));
    // The library's own: Back, Previous / Next Clip, Find Similar Poses.
    for (const char* name :
        { "actionBackToLibrary", "actionPreviousClip", "actionNextClip", "actionFindSimilarPoses" })
        QVERIFY2(library.findChild<QAction*>(QLatin1String(name)), name);
    // The title names the clip.
    QVERIFY2(library.windowTitle().contains(QString::fromStdString(row.relPath)),
        qPrintable(library.windowTitle()));
    // Screenshots of both windows for a person to compare (KEYPOSE_SHOT_DIR set).
    const QString shots = qEnvironmentVariable("KEYPOSE_SHOT_DIR");
    if (!shots.isEmpty()) {
        QTest::qWait(500);
        for (auto [window, view, name] :
            { std::tuple<QMainWindow*, ClipView*, const char*> {
                  &library, library.clipView(), "library-clip-page.png" },
                { &standalone, standalone.clipView(), "clip-window.png" } }) {
            QImage image = window->grab().toImage();
            view->paintViewInto(image, window);
            QVERIFY(image.save(QDir(shots).filePath(QLatin1String(name))));
        }
    }
}

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("KeyposeTest"));
    QApplication::setApplicationName(QStringLiteral("keypose-library-test"));
    TestLibraryWindow test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_library_window.moc"

