// Curating in the library window (issue 17) on a temporary copy of six real clips: keys 0–5 on a
// tile store its rating in library.db (read back through a second Library, not the window's),
// Alt+1–5 toggle its colour label, the context menu's Rating ▸ submenu, the rating / label / tag /
// ground truth / notes filters show exactly the clips that pass (computed here from the second
// Library), the text filter matches tags, Ctrl+F focuses it, one button clears every filter, a tag
// set by `keypose-cli tag` while the window is open shows up after the outside-change poll, and the
// table's Rating / Label / Tags columns sort. KEYPOSE_CURATING_SCREENSHOT=FILE saves the window's
// own grab of the tagged, filtered grid. Needs a GL context (thumbnails): Xvfb, label "gl".
#include "tests/qt_test_support.h"
#include "ui/library/curating.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/library/thumbnail_scheduler.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QContextMenuEvent>
#include <QFile>
#include <QHeaderView>
#include <QLineEdit>
#include <QMenu>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTableView>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>
#include <set>

using namespace keypose;
using namespace keypose::ui;
using library::ColourLabel;

namespace {

const char* const kClips[] = { "bvh/07_01.bvh", "bvh/07_02.bvh", "bvh/02_01.bvh", "bvh/08_01.bvh",
    "bvh/09_01.bvh", "bvh/13_10.bvh" };

bool waitFor(QSignalSpy& spy, int ms)
{
    return QTest::qWaitFor([&] { return !spy.isEmpty(); }, ms);
}

// The paths the window shows now, in its order.
std::set<std::string> shownPaths(const LibraryWindow& w)
{
    std::set<std::string> out;
    for (int r = 0; r < w.filterModel()->rowCount(); ++r)
        out.insert(w.filterModel()->clipAt(r)->relPath);
    return out;
}

} // namespace

class TestLibraryCurating : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void keyThreeOnATileStoresRatingThree();
    void altDigitsToggleTheColourLabel();
    void contextMenuRatesTheClickedClip();
    void filtersShowExactlyTheClipsThatPass();
    void tagFromTheCommandLineShowsAfterThePoll();
    void ctrlFFocusesTheTextAndClearResetsEveryFilter();
    void tableColumnsSortByRating();
    void tagChangesAreOnlyWhatWasEdited();
    void screenshotOfTheTaggedFilteredGrid();

private:
    qint64 idOf(const char* rel) const;
    // The window's library read by a connection of its own, as another process would.
    std::unique_ptr<library::Library> second() const
    {
        return library::Library::open(m_root.toStdString());
    }
    void selectTile(qint64 id);

    QTemporaryDir m_dir;
    QString m_root;
    std::unique_ptr<LibraryWindow> m_window;
};

void TestLibraryCurating::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", probe);
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(m_dir.isValid());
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
    m_window->activateWindow(); // keys go to the focus widget of the active window
    QVERIFY(QTest::qWaitForWindowActive(m_window.get()));
    QSignalSpy opened(m_window.get(), &LibraryWindow::libraryOpened);
    QSignalSpy indexed(m_window.get(), &LibraryWindow::indexingFinished);
    m_window->openLibrary(m_root);
    QVERIFY(waitFor(opened, 30000));
    QVERIFY(waitFor(indexed, 120000));
    QCOMPARE(m_window->model()->rowCount(), int(std::size(kClips)));
}

qint64 TestLibraryCurating::idOf(const char* rel) const
{
    const std::optional<library::ClipRow> row = m_window->library()->files().clipByPath(rel);
    return row ? row->id : -1;
}

void TestLibraryCurating::selectTile(qint64 id)
{
    LibraryWindow& w = *m_window;
    w.setGridMode(true);
    const QModelIndex index = w.filterModel()->indexOfId(id);
    QVERIFY(index.isValid());
    // The window tests share one X server (ctest -j2 under one Xvfb): another test's window
    // may have been activated since; keys need this window active.
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    w.grid()->setFocus();
    w.grid()->selectionModel()->setCurrentIndex(index, QItemSelectionModel::ClearAndSelect);
    QVERIFY(QTest::qWaitFor([&] { return w.grid()->hasFocus(); }, 5000));
}

void TestLibraryCurating::keyThreeOnATileStoresRatingThree()
{
    const qint64 id = idOf("bvh/07_01.bvh");
    selectTile(id);
    QCOMPARE(second()->curating().curation(id).rating, 0);
    QTest::keyClick(m_window->grid(), Qt::Key_3);
    QCOMPARE(second()->curating().curation(id).rating, 3);
    // The other clips are untouched, and the tile shows it at once.
    for (const library::ClipRow& r : second()->clips())
        QCOMPARE(r.rating, r.id == id ? 3 : 0);
    QCOMPARE(m_window->model()->clipById(id)->rating, 3);
    QTest::keyClick(m_window->grid(), Qt::Key_5);
    QCOMPARE(second()->curating().curation(id).rating, 5);
    QTest::keyClick(m_window->grid(), Qt::Key_0);
    QCOMPARE(second()->curating().curation(id).rating, 0);
    QTest::keyClick(m_window->grid(), Qt::Key_3);
    QCOMPARE(second()->curating().curation(id).rating, 3);
    // Typing digits in the text filter stays typing: no rating changes.
    m_window->findChild<QLineEdit*>(QStringLiteral("libraryFilterText"))->setFocus();
    QTest::keyClick(
        m_window->findChild<QLineEdit*>(QStringLiteral("libraryFilterText")), Qt::Key_1);
    QCOMPARE(second()->curating().curation(id).rating, 3);
    m_window->setFilter(LibraryFilter {});
}

void TestLibraryCurating::altDigitsToggleTheColourLabel()
{
    const qint64 id = idOf("bvh/07_02.bvh");
    selectTile(id);
    QTest::keyClick(m_window->grid(), Qt::Key_1, Qt::AltModifier);
    QCOMPARE(second()->curating().curation(id).label, ColourLabel::Red);
    QTest::keyClick(m_window->grid(), Qt::Key_4, Qt::AltModifier);
    QCOMPARE(second()->curating().curation(id).label, ColourLabel::Blue);
    QTest::keyClick(m_window->grid(), Qt::Key_4, Qt::AltModifier); // again: off (darktable)
    QCOMPARE(second()->curating().curation(id).label, ColourLabel::None);
    QTest::keyClick(m_window->grid(), Qt::Key_3, Qt::AltModifier);
    QCOMPARE(second()->curating().curation(id).label, ColourLabel::Green);
    QCOMPARE(m_window->model()->clipById(id)->label, ColourLabel::Green);
}

void TestLibraryCurating::contextMenuRatesTheClickedClip()
{
    LibraryWindow& w = *m_window;
    const qint64 id = idOf("bvh/02_01.bvh");
    w.setGridMode(true);
    const QRect rect = w.grid()->visualRect(w.filterModel()->indexOfId(id));
    QVERIFY(rect.isValid());
    bool found = false;
    // The menu is modal: picked from a timer once it is up.
    QTimer::singleShot(300, this, [&] {
        auto* menu = qobject_cast<QMenu*>(QApplication::activePopupWidget());
        if (menu) {
            auto* rate = menu->findChild<QAction*>(QStringLiteral("actionRate4"));
            found = rate && menu->findChild<QMenu*>(QStringLiteral("menuLabel"))
                && menu->findChild<QAction*>(QStringLiteral("actionEditTags"));
            if (rate)
                rate->trigger();
            menu->close();
        }
    });
    QContextMenuEvent event(
        QContextMenuEvent::Mouse, rect.center(), w.grid()->viewport()->mapToGlobal(rect.center()));
    QApplication::sendEvent(w.grid()->viewport(), &event);
    QVERIFY(found);
    QCOMPARE(second()->curating().curation(id).rating, 4);
}

void TestLibraryCurating::filtersShowExactlyTheClipsThatPass()
{
    LibraryWindow& w = *m_window;
    // More state, from the window and from another writer.
    w.changeTags({ QStringLiteral("walk") }, {}, { idOf("bvh/07_01.bvh"), idOf("bvh/07_02.bvh") });
    w.rateClips(1, { idOf("bvh/08_01.bvh") });
    {
        auto other = second();
        other->setNote(idOf("bvh/09_01.bvh"), "too short");
        other->changeTruthMarks(idOf("bvh/13_10.bvh"), { 10, 40 }, {});
    }
    QSignalSpy refreshed(&w, &LibraryWindow::tilesRefreshed);
    w.checkOutsideChanges();
    QVERIFY(waitFor(refreshed, 10000));

    const std::vector<library::ClipRow> truth = second()->clips();
    const auto expect = [&](auto pass) {
        std::set<std::string> out;
        for (const library::ClipRow& r : truth)
            if (pass(r))
                out.insert(r.relPath);
        return out;
    };
    CurationFilterBar* bar = w.curationFilters();
    // Rating ≥ 3 through the combo box, as a person picks it.
    bar->ratingBox()->setCurrentIndex(bar->ratingBox()->findData(3));
    const auto rated = expect([](const library::ClipRow& r) { return r.rating >= 3; });
    QCOMPARE(rated, (std::set<std::string> { "bvh/07_01.bvh", "bvh/02_01.bvh" }));
    QCOMPARE(shownPaths(w), rated);
    bar->ratingBox()->setCurrentIndex(bar->ratingBox()->findData(1));
    QCOMPARE(shownPaths(w), expect([](const library::ClipRow& r) { return r.rating >= 1; }));
    bar->ratingBox()->setCurrentIndex(0);
    bar->labelBox()->setCurrentIndex(bar->labelBox()->findData(int(ColourLabel::Green)));
    QCOMPARE(shownPaths(w), (std::set<std::string> { "bvh/07_02.bvh" }));
    bar->labelBox()->setCurrentIndex(bar->labelBox()->findData(int(ColourLabel::None)));
    QCOMPARE(shownPaths(w),
        expect([](const library::ClipRow& r) { return r.label == ColourLabel::None; }));
    bar->labelBox()->setCurrentIndex(0);
    const int walk = bar->tagBox()->findText(QStringLiteral("walk"));
    QVERIFY2(walk > 0, "the tag filter offers the library's tags");
    bar->tagBox()->setCurrentIndex(walk);
    QCOMPARE(shownPaths(w), (std::set<std::string> { "bvh/07_01.bvh", "bvh/07_02.bvh" }));
    bar->tagBox()->setCurrentIndex(0);
    bar->truthBox()->setChecked(true);
    QCOMPARE(shownPaths(w), (std::set<std::string> { "bvh/13_10.bvh" }));
    bar->truthBox()->setChecked(false);
    bar->notesBox()->setChecked(true);
    QCOMPARE(shownPaths(w), (std::set<std::string> { "bvh/09_01.bvh" }));
    bar->notesBox()->setChecked(false);
    // The text filter matches tags too (no path holds "wal").
    LibraryFilter f;
    f.text = QStringLiteral("WAL");
    w.setFilter(f);
    QCOMPARE(shownPaths(w), (std::set<std::string> { "bvh/07_01.bvh", "bvh/07_02.bvh" }));
    w.setFilter(LibraryFilter {});
    QCOMPARE(int(shownPaths(w).size()), int(std::size(kClips)));
}

void TestLibraryCurating::tagFromTheCommandLineShowsAfterThePoll()
{
    LibraryWindow& w = *m_window;
    const qint64 id = idOf("bvh/08_01.bvh");
    QProcess cli;
    cli.start(QStringLiteral(KEYPOSE_CLI),
        { QStringLiteral("tag"), m_root, QStringLiteral("bvh/08_01.bvh"), QStringLiteral("--add"),
            QStringLiteral("from the shell"), QStringLiteral("--label"),
            QStringLiteral("purple") });
    QVERIFY(cli.waitForFinished(60000));
    QCOMPARE(cli.exitCode(), 0);
    // No call from the test: the window's own one-second poll notices.
    QVERIFY(QTest::qWaitFor(
        [&] {
            const library::ClipRow* row = w.model()->clipById(id);
            return row && row->tags == std::vector<std::string> { "from the shell" }
            && row->label == ColourLabel::Purple;
        },
        10000));
    const QModelIndex index = w.filterModel()->indexOfId(id);
    QVERIFY(
        index.data(Qt::ToolTipRole).toString().contains(QStringLiteral("tags: from the shell")));
    QVERIFY(QTest::qWaitFor(
        [&] {
            return w.curationFilters()->tagBox()->findText(QStringLiteral("from the shell")) > 0;
        },
        5000));
    LibraryFilter f;
    f.tag = QStringLiteral("FROM THE SHELL");
    w.setFilter(f);
    QCOMPARE(shownPaths(w), (std::set<std::string> { "bvh/08_01.bvh" }));
    w.setFilter(LibraryFilter {});
}

void TestLibraryCurating::ctrlFFocusesTheTextAndClearResetsEveryFilter()
{
    LibraryWindow& w = *m_window;
    auto* text = w.findChild<QLineEdit*>(QStringLiteral("libraryFilterText"));
    QVERIFY(text);
    w.activateWindow();  // as in selectTile
    QVERIFY(QTest::qWaitForWindowActive(&w));
    w.grid()->setFocus();
    QVERIFY(QTest::qWaitFor([&] { return w.grid()->hasFocus(); }, 5000));
    QTest::keyClick(w.grid(), Qt::Key_F, Qt::ControlModifier);
    QVERIFY(text->hasFocus());
    LibraryFilter f;
    f.text = QStringLiteral("07");
    f.minRating = 2;
    f.label = int(ColourLabel::Red);
    f.tag = QStringLiteral("walk");
    f.truthOnly = f.notesOnly = f.editedOnly = f.problemsOnly = true;
    f.minDuration = 1;
    f.format = QStringLiteral("bvh");
    w.setFilter(f);
    QCOMPARE(w.filterModel()->rowCount(), 0);
    QTest::mouseClick(w.curationFilters()->clearButton(), Qt::LeftButton);
    QCOMPARE(w.filterModel()->filter(), LibraryFilter {});
    QCOMPARE(w.filterModel()->rowCount(), int(std::size(kClips)));
    QVERIFY(text->text().isEmpty());
    QCOMPARE(w.curationFilters()->ratingBox()->currentIndex(), 0);
    QVERIFY(!w.curationFilters()->truthBox()->isChecked());
}

void TestLibraryCurating::tableColumnsSortByRating()
{
    LibraryWindow& w = *m_window;
    w.setGridMode(false);
    QHeaderView* header = w.table()->horizontalHeader();
    QCOMPARE(w.model()
                 ->headerData(LibraryModel::RatingColumn, Qt::Horizontal, Qt::DisplayRole)
                 .toString(),
        QStringLiteral("Rating"));
    QCOMPARE(
        w.model()->headerData(LibraryModel::TagsColumn, Qt::Horizontal, Qt::DisplayRole).toString(),
        QStringLiteral("Tags"));
    header->setSortIndicator(LibraryModel::RatingColumn, Qt::DescendingOrder);
    std::vector<int> ratings;
    for (int r = 0; r < w.filterModel()->rowCount(); ++r)
        ratings.push_back(w.filterModel()->clipAt(r)->rating);
    QVERIFY(std::is_sorted(ratings.rbegin(), ratings.rend()));
    QCOMPARE(ratings.front(), 4); // 02_01 (the context menu's)
    QCOMPARE(w.filterModel()->index(0, LibraryModel::RatingColumn).data().toString(),
        QStringLiteral("★★★★☆"));
    header->setSortIndicator(LibraryModel::PathColumn, Qt::AscendingOrder);
    w.setGridMode(true);
}

void TestLibraryCurating::tagChangesAreOnlyWhatWasEdited()
{
    const std::vector<std::string> now { "Heel strike", "walk" };
    TagChanges c = tagChanges(now, QStringLiteral("walk, heel STRIKE"));
    QVERIFY(c.add.isEmpty() && c.remove.isEmpty());
    c = tagChanges(now, QStringLiteral(" walk ,, run ,Run"));
    QCOMPARE(c.add, QStringList { QStringLiteral("run") });
    QCOMPARE(c.remove, QStringList { QStringLiteral("Heel strike") });
    c = tagChanges(now, QString());
    QCOMPARE(c.remove, (QStringList { QStringLiteral("Heel strike"), QStringLiteral("walk") }));
}

void TestLibraryCurating::screenshotOfTheTaggedFilteredGrid()
{
    const QString path = qEnvironmentVariable("KEYPOSE_CURATING_SCREENSHOT");
    if (path.isEmpty())
        QSKIP("KEYPOSE_CURATING_SCREENSHOT not set");
    LibraryWindow& w = *m_window;
    w.rateClips(5, { idOf("bvh/13_10.bvh") });
    w.toggleLabel(ColourLabel::Yellow, { idOf("bvh/02_01.bvh") });
    w.setGridMode(true);
    LibraryFilter f;
    f.minRating = 1;
    w.setFilter(f);
    w.grid()->hoverAt(w.filterModel()->indexOfId(idOf("bvh/07_01.bvh")).row(), 0.5);
    // Until every shown tile's thumbnails are in (rendered off the UI thread).
    (void)QTest::qWaitFor(
        [&] {
            for (int r = 0; r < w.filterModel()->rowCount(); ++r)
                for (int frame : w.grid()->stripFramesAt(r))
                    if (!w.thumbnails()->find({ w.filterModel()->idAt(r), frame }))
                        return false;
            return true;
        },
        60000);
    QTest::qWait(300);
    QVERIFY(w.grab().save(path));
}

QTEST_MAIN(TestLibraryCurating)
#include "test_library_curating.moc"
