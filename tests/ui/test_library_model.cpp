// The library models on rows made from the real clips (tests/ui/test_library_support.h reads and
// analyses each clip directly, not through the library index): QAbstractItemModelTester through
// resets, inserts, replacements, removals, filters and sorts; every filter checked against the
// clips themselves; sorting numeric columns as numbers; next / previous in the shown order; the
// folder tree's counts against the folders on disk. Offscreen (label "ui").
#include "tests/qt_test_support.h"
#include "tests/ui/test_library_support.h"
#include "ui/library/folder_tree.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_filter.h"
#include "ui/library/library_model.h"

#include <QAbstractItemModelTester>
#include <QDirIterator>
#include <QFile>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <set>

using namespace keypose;
using namespace keypose::ui;

class TestLibraryModel : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void modelStaysConsistentThroughChanges();
    void textFilterMatchesFileNames();
    void rangeFormatAndFlagFiltersAgreeWithTheClips();
    void problemsFilterShowsTheBadFileWithItsError();
    void numericColumnsSortAsNumbers();
    void neighbourWalksTheShownOrder();
    void folderTreeCountsTheFilesOnDisk();
    void tileStripFollowsTheHoveredKeypose();
    void tileHighlightsTheKeyposeUnderThePointer();
    void durationFilterKeepsTheDurationShown();

private:
    QString m_root;
    QTemporaryDir m_dir;       // the shared clips plus one bad file
    std::vector<library::ClipRow> m_rows;
};

void TestLibraryModel::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", probe);
    m_root = keypose::test::mocapDir();
    m_rows = keypose::test::rowsFromFolder(m_root);
    QVERIFY(m_rows.size() >= 30);
    for (const auto& r : m_rows)
        QVERIFY2(r.problem.empty(), r.problem.c_str());  // the shared clips all read
}

void TestLibraryModel::modelStaysConsistentThroughChanges()
{
    LibraryModel model;
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    QAbstractItemModelTester t1(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    QAbstractItemModelTester t2(&proxy, QAbstractItemModelTester::FailureReportingMode::QtTest);
    proxy.sort(LibraryModel::DurationColumn, Qt::DescendingOrder);

    std::vector<library::ClipRow> firstHalf(m_rows.begin(), m_rows.begin() + m_rows.size() / 2);
    model.setClips(firstHalf);
    QCOMPARE(model.rowCount(), int(firstHalf.size()));
    // The indexer reports the rest one by one, then a re-analysis of one clip.
    for (size_t i = firstHalf.size(); i < m_rows.size(); ++i)
        model.upsertClip(m_rows[i]);
    QCOMPARE(model.rowCount(), int(m_rows.size()));
    library::ClipRow changed = m_rows[3];
    changed.duration = 1000;
    model.upsertClip(changed);
    QCOMPARE(model.rowCount(), int(m_rows.size()));
    QCOMPARE(proxy.idAt(0), changed.id);  // the longest now, sorted to the top at once
    // An edit from the clip view shows at once.
    model.setKeyposes(m_rows[5].id, {1, 2, 3, 4, 5, 6, 7}, true);
    QCOMPARE(model.index(model.rowOfId(m_rows[5].id), 0).data(LibraryModel::KeyposeCountRole)
                 .toInt(), 7);
    QVERIFY(model.clipById(m_rows[5].id)->edited);
    LibraryFilter f;
    f.editedOnly = true;
    proxy.setFilter(f);
    QCOMPARE(proxy.rowCount(), 1);
    proxy.setFilter({});
    model.removeClip(m_rows[0].id);
    QCOMPARE(model.rowCount(), int(m_rows.size()) - 1);
    QCOMPARE(model.rowOfId(m_rows[0].id), -1);
    QCOMPARE(model.rowOfId(m_rows[1].id), 0);  // ids re-indexed after the removal
    QCOMPARE(proxy.rowCount(), int(m_rows.size()) - 1);
}

void TestLibraryModel::textFilterMatchesFileNames()
{
    LibraryModel model;
    model.setClips(m_rows);
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    // Second path: the files on disk whose name contains "07_" (any case), by QDirIterator.
    int onDisk = 0;
    QDirIterator it(m_root, {QStringLiteral("*07_*.bvh"), QStringLiteral("*07_*.amc")},
                    QDir::Files, QDirIterator::Subdirectories);
    while (it.hasNext()) {
        it.next();
        ++onDisk;
    }
    QVERIFY(onDisk >= 3);
    LibraryFilter f;
    f.text = QStringLiteral("07_");
    proxy.setFilter(f);
    QCOMPARE(proxy.rowCount(), onDisk);
    f.text = QStringLiteral("BVH-OTHER/");  // a folder part, other case
    proxy.setFilter(f);
    QCOMPARE(proxy.rowCount(), int(QDir(m_root + QStringLiteral("/bvh-other"))
                                       .entryList({QStringLiteral("*.bvh")}, QDir::Files).size()));
    f.text = QStringLiteral("no such clip");
    proxy.setFilter(f);
    QCOMPARE(proxy.rowCount(), 0);
}

void TestLibraryModel::rangeFormatAndFlagFiltersAgreeWithTheClips()
{
    LibraryModel model;
    model.setClips(m_rows);
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    QAbstractItemModelTester tester(&proxy, QAbstractItemModelTester::FailureReportingMode::QtTest);
    // Duration 2–6 s and 3–8 keyposes: every shown row inside, every hidden row outside one of
    // the ranges (durations read back from the clips themselves, by clip id).
    LibraryFilter f;
    f.minDuration = 2;
    f.maxDuration = 6;
    f.minKeyposes = 3;
    f.maxKeyposes = 8;
    proxy.setFilter(f);
    std::set<std::int64_t> shown;
    for (int r = 0; r < proxy.rowCount(); ++r)
        shown.insert(proxy.idAt(r));
    QVERIFY(!shown.empty());
    QVERIFY(int(shown.size()) < model.rowCount());
    for (const auto& row : m_rows) {
        const Clip clip = loadClip(QDir(m_root).filePath(QString::fromStdString(row.relPath))
                                       .toStdString());
        // Compared as shown, to the tenth of a second (issue 15: "30.0 s" is inside 10–30 s).
        const double seconds
            = std::round(clip.motion.frameCount() * clip.motion.frameTime * 10) / 10;
        const bool inside = seconds >= 2 && seconds <= 6 && row.keyposes.size() >= 3
            && row.keyposes.size() <= 8;
        QVERIFY2(inside == (shown.count(row.id) > 0), row.relPath.c_str());
    }
    // Format: the ASF/AMC clips are the .amc files on disk.
    f = {};
    f.format = QStringLiteral("asf-amc");
    proxy.setFilter(f);
    QCOMPARE(proxy.rowCount(), int(QDir(m_root + QStringLiteral("/asf-amc"))
                                       .entryList({QStringLiteral("*.amc")}, QDir::Files).size()));
    // Edited only: none until a clip is edited.
    f = {};
    f.editedOnly = true;
    proxy.setFilter(f);
    QCOMPARE(proxy.rowCount(), 0);
    model.setKeyposes(m_rows[2].id, {10, 20}, true);
    QCOMPARE(proxy.rowCount(), 1);
    QCOMPARE(proxy.idAt(0), m_rows[2].id);
}

void TestLibraryModel::problemsFilterShowsTheBadFileWithItsError()
{
    // A temporary library: two real clips and a file of garbage with a .bvh name.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QDir().mkpath(dir.filePath(QStringLiteral("bvh")));
    for (const char* name : {"bvh/07_01.bvh", "bvh/02_01.bvh"})
        QVERIFY(QFile::copy(QDir(m_root).filePath(QLatin1String(name)),
                            dir.filePath(QLatin1String(name))));
    QFile bad(dir.filePath(QStringLiteral("bvh/broken.bvh")));
    QVERIFY(bad.open(QIODevice::WriteOnly));
    bad.write("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n");
    bad.close();
    const auto rows = keypose::test::rowsFromFolder(dir.path(), false);
    QCOMPARE(rows.size(), size_t(3));
    LibraryModel model;
    model.setClips(rows);
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    LibraryFilter f;
    f.problemsOnly = true;
    proxy.setFilter(f);
    QCOMPARE(proxy.rowCount(), 1);
    const QModelIndex problem = proxy.index(0, LibraryModel::ProblemsColumn);
    QVERIFY(problem.data().toString().contains(QStringLiteral("broken.bvh")));
    QVERIFY(problem.data().toString().contains(QStringLiteral("error")));
    QCOMPARE(proxy.index(0, 0).data(LibraryModel::NameRole).toString(), QStringLiteral("broken.bvh"));
    // A missing file is a problem too, with its edits kept.
    auto gone = rows[0];
    gone.missing = true;
    model.upsertClip(gone);
    QCOMPARE(proxy.rowCount(), 2);
}

void TestLibraryModel::numericColumnsSortAsNumbers()
{
    LibraryModel model;
    model.setClips(m_rows);
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    // Frames as numbers: a text sort would put "1000" before "900".
    for (auto order : {Qt::AscendingOrder, Qt::DescendingOrder}) {
        proxy.sort(LibraryModel::FramesColumn, order);
        for (int r = 1; r < proxy.rowCount(); ++r) {
            const int a = model.clipById(proxy.idAt(r - 1))->frames;
            const int b = model.clipById(proxy.idAt(r))->frames;
            QVERIFY(order == Qt::AscendingOrder ? a <= b : a >= b);
        }
    }
    std::set<int> digits;
    for (const auto& row : m_rows)
        digits.insert(int(QString::number(row.frames).size()));
    QVERIFY(digits.size() >= 2);  // the check above could fail on a text sort
    proxy.sort(LibraryModel::KeyposesColumn, Qt::AscendingOrder);
    for (int r = 1; r < proxy.rowCount(); ++r)
        QVERIFY(model.clipById(proxy.idAt(r - 1))->keyposes.size()
                <= model.clipById(proxy.idAt(r))->keyposes.size());
    proxy.sort(LibraryModel::PathColumn, Qt::AscendingOrder);
    QCOMPARE(proxy.index(0, 0).data().toString(), QString::fromStdString(m_rows.front().relPath));
}

void TestLibraryModel::neighbourWalksTheShownOrder()
{
    LibraryModel model;
    model.setClips(m_rows);
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    LibraryFilter f;
    f.format = QStringLiteral("bvh");
    proxy.setFilter(f);
    proxy.sort(LibraryModel::DurationColumn, Qt::AscendingOrder);
    // Walking next from the first row visits every shown clip once, in the shown order, each
    // with a duration no shorter than the one before; previous walks it back.
    std::vector<std::int64_t> walk {proxy.idAt(0)};
    while (true) {
        const std::int64_t next = proxy.neighbour(walk.back(), +1);
        if (next < 0)
            break;
        walk.push_back(next);
    }
    QCOMPARE(int(walk.size()), proxy.rowCount());
    for (size_t i = 1; i < walk.size(); ++i) {
        QVERIFY(model.clipById(walk[i])->format == "bvh");
        QVERIFY(model.clipById(walk[i - 1])->duration <= model.clipById(walk[i])->duration);
    }
    QCOMPARE(proxy.neighbour(walk.back(), -1), walk[walk.size() - 2]);
    QCOMPARE(proxy.neighbour(walk.front(), -1), std::int64_t(-1));
    // A clip the filter hides has no neighbours.
    const auto amc = std::find_if(m_rows.begin(), m_rows.end(),
                                  [](const auto& r) { return r.format == "asf-amc"; });
    QVERIFY(amc != m_rows.end());
    QCOMPARE(proxy.neighbour(amc->id, +1), std::int64_t(-1));
}

void TestLibraryModel::folderTreeCountsTheFilesOnDisk()
{
    LibraryModel model;
    FolderTreeModel tree(&model, QStringLiteral("mocap"));
    QAbstractItemModelTester tester(&tree, QAbstractItemModelTester::FailureReportingMode::QtTest);
    model.setClips(m_rows);
    QTRY_COMPARE(tree.index(0, 0).data(FolderTreeModel::ClipCountRole).toInt(), int(m_rows.size()));
    QCOMPARE(tree.rowCount(), 1);
    const QModelIndex root = tree.index(0, 0);
    QCOMPARE(root.data(FolderTreeModel::ClipCountRole).toInt(), int(m_rows.size()));
    const QStringList folders = QDir(m_root).entryList(QDir::Dirs | QDir::NoDotAndDotDot);
    for (const QString& folder : folders) {
        const int onDisk = int(QDir(QDir(m_root).filePath(folder))
                                   .entryList({QStringLiteral("*.bvh"), QStringLiteral("*.amc")},
                                              QDir::Files).size());
        const QModelIndex item = tree.indexOfFolder(folder);
        if (onDisk == 0) {
            QVERIFY(!item.isValid());
            continue;
        }
        QVERIFY2(item.isValid(), qPrintable(folder));
        QCOMPARE(item.parent(), root);
        QCOMPARE(item.data(FolderTreeModel::ClipCountRole).toInt(), onDisk);
        // The folder filter shows the same clips.
        LibraryFilterModel proxy;
        proxy.setSourceModel(&model);
        LibraryFilter f;
        f.folder = folder;
        proxy.setFilter(f);
        QCOMPARE(proxy.rowCount(), onDisk);
    }
    // A clip in a new nested folder adds the folder under its parent.
    library::ClipRow nested = m_rows[0];
    nested.id = 9999;
    nested.relPath = "bvh/takes/new.bvh";
    model.upsertClip(nested);
    QTRY_VERIFY(tree.indexOfFolder(QStringLiteral("bvh/takes")).isValid());
    const QModelIndex takes = tree.indexOfFolder(QStringLiteral("bvh/takes"));
    QVERIFY(takes.isValid());
    QCOMPARE(takes.parent(), tree.indexOfFolder(QStringLiteral("bvh")));
    QCOMPARE(tree.index(0, 0).data(FolderTreeModel::ClipCountRole).toInt(), int(m_rows.size()) + 1);
}

void TestLibraryModel::tileStripFollowsTheHoveredKeypose()
{
    // Hand-worked with 4 thumbnails per tile: the window of 4 keeps the hovered one inside,
    // centred where it can be, and never runs past either end.
    const TileLayout layout;
    QCOMPARE(layout.stripCount(), 4);
    const std::vector<int> keys {10, 20, 30, 40, 50, 60};
    QCOMPARE(layout.stripFrames(keys, -1), (std::vector<int> {10, 20, 30, 40}));
    QCOMPARE(layout.stripFrames(keys, 0), (std::vector<int> {10, 20, 30, 40}));
    QCOMPARE(layout.stripFrames(keys, 3), (std::vector<int> {20, 30, 40, 50}));
    QCOMPARE(layout.stripFrames(keys, 5), (std::vector<int> {30, 40, 50, 60}));
    QCOMPARE(layout.stripFrames({7, 9}, 1), (std::vector<int> {7, 9}));
    QCOMPARE(layout.stripFrames({}, -1), std::vector<int> {});
}

void TestLibraryModel::tileHighlightsTheKeyposeUnderThePointer()
{
    // Issue 15: right-click on a tile's 2nd thumbnail offered the 3rd's frame. Two real clips'
    // tiles, one edited down to 2 keyposes and one to 6 (more than its strip shows).
    using L = TileLayout;
    LibraryModel model;
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    model.setClips({m_rows[0], m_rows[1]});
    model.setKeyposes(m_rows[0].id, {10, 20}, true);
    model.setKeyposes(m_rows[1].id, {10, 20, 30, 40, 50, 60}, true);
    LibraryGridView grid;
    grid.setModel(&proxy);
    const int two = proxy.indexOfId(m_rows[0].id).row();
    const int six = proxy.indexOfId(m_rows[1].id).row();
    // The pointer's fraction across a tile (its item rect: the tile and its spacing) at pixel x.
    const TileLayout tile = grid.tileLayout();
    QCOMPARE(tile.stripCount(), 4);  // the hand-worked figures below are for 4 thumbnails
    const double width = tile.width + L::kSpacing;
    const int stripLeft = L::kSpacing / 2 + L::kPadding;
    auto cellCentre = [&](int cell) {
        return (stripLeft + cell * (tile.thumb + L::kGap) + tile.thumb / 2) / width;
    };
    // Hand-worked: the 2nd thumbnail of a 2-keypose tile is its 2nd keypose.
    grid.hoverAt(two, cellCentre(1));
    QCOMPARE(grid.highlightedFrame(two), 20);
    QCOMPARE(grid.stripFramesAt(two), (std::vector<int> {10, 20}));
    // 6 keyposes, pointer on the 2nd cell (124 px of 328, 0.378 of the way): the scrub reaches
    // the 3rd keypose (30), so the strip scrolls by one to draw 30 in the 2nd cell.
    grid.hoverAt(six, cellCentre(1));
    QCOMPARE(grid.highlightedFrame(six), 30);
    QCOMPARE(grid.stripFramesAt(six), (std::vector<int> {20, 30, 40, 50}));
    // Everywhere over a strip the highlighted frame is the one drawn in the cell under the
    // pointer, and a sweep across the tile steps through every keypose once, in time order.
    for (int row : {two, six}) {
        const std::vector<int> keys = proxy.clipAt(row)->keyposes;
        std::vector<int> seen;
        for (int x = 0; x < int(width); ++x) {
            grid.hoverAt(row, x / width);
            const int f = grid.highlightedFrame(row);
            const std::vector<int> strip = grid.stripFramesAt(row);
            const int cell = (x - stripLeft) / (tile.thumb + L::kGap);
            const int inCell = x - stripLeft - cell * (tile.thumb + L::kGap);
            if (x >= stripLeft && inCell < tile.thumb && cell < int(strip.size()))
                QCOMPARE(f, strip[size_t(cell)]);
            if (seen.empty() || seen.back() != f)
                seen.push_back(f);
        }
        QCOMPARE(seen, keys);
    }
}

void TestLibraryModel::durationFilterKeepsTheDurationShown()
{
    // Issue 15: a 10–30 s filter dropped a clip shown as "30.0 s". Each real clip is kept by a
    // filter from and to the duration its Duration cell shows (read back from the text).
    LibraryModel model;
    LibraryFilterModel proxy;
    proxy.setSourceModel(&model);
    model.setClips(m_rows);
    int notOnTheTenth = 0;
    for (const library::ClipRow& row : m_rows) {
        const QString text = model.index(model.rowOfId(row.id), LibraryModel::DurationColumn)
                                 .data(Qt::DisplayRole).toString();
        QVERIFY2(text.endsWith(QStringLiteral(" s")), qPrintable(text));
        const double shown = text.chopped(2).toDouble();
        notOnTheTenth += std::abs(shown - row.duration) > 1e-9;
        LibraryFilter f;
        f.minDuration = shown;
        f.maxDuration = shown;
        proxy.setFilter(f);
        QVERIFY2(proxy.indexOfId(row.id).isValid(),
                 qPrintable(QStringLiteral("%1 shown as %2 (%3 s)")
                                .arg(QString::fromStdString(row.relPath), text)
                                .arg(row.duration, 0, 'g', 10)));
    }
    QVERIFY(notOnTheTenth > 0); // the case that was dropped is among the real clips
}

QTEST_MAIN(TestLibraryModel)
#include "test_library_model.moc"
