// The rest of issue 17's asset-browser items in the library window, on a temporary copy of real
// clips: Find Similar Poses with the results bar's options (checked against a second Library's
// search, core tested against a hand-worked case in tests/core) and the filter bar filtering the
// results; Clip ▸ Notes… stored in library.db on Save (read back through a second Library),
// Cancel forgetting, another writer's note merged, a failed save keeping the text, the clip
// window of a single file with the entry off; Selection ▸ Re-analyse with Parameters… storing
// the parameters per clip and re-analysing exactly those clips (their keyposes equal analyze()
// of the file with those parameters, worked out here); hover playback at real speed and stopped
// at once on leave (no frame delivered after it). KEYPOSE_BROWSE_SCREENSHOTS=DIR saves the
// results page and the notes editor. GL (Xvfb), label "gl".
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "ui/library/batch_actions.h"
#include "ui/library/hover_player.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/library/notes_editor.h"
#include "ui/library/similar_view.h"
#include "ui/main_window.h"
#include "ui/session/clip_view.h"

#include <QAction>
#include <QCheckBox>
#include <QApplication>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QTimer>
#include <QElapsedTimer>
#include <QLabel>
#include <QMenu>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSignalSpy>
#include <QSpinBox>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <set>

using namespace keypose;
using namespace keypose::ui;

namespace {

const char* const kClips[] = { "bvh/02_01.bvh", "bvh/05_20.bvh", "bvh/07_01.bvh",
    "bvh/07_02.bvh", "bvh/07_03.bvh", "bvh/08_01.bvh", "bvh/09_01.bvh", "bvh/12_01.bvh" };

bool waitFor(QSignalSpy& spy, int ms, int count = 1)
{
    return QTest::qWaitFor([&] { return spy.count() >= count; }, ms);
}

} // namespace

class TestLibraryBrowse : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void init();
    void similarOptionsLeaveOutTheClipKeepOnePerClipAndCount();
    void similarOptionsAreRemembered();
    void filterBarFiltersTheResults();
    void notesAreStoredOnSaveAndCancelForgets();
    void outsideNoteIsMergedAndTypedTextKept();
    void failedSaveKeepsTheTextAndSaysSo();
    void clipWindowOfASingleFileHasNotesOff();
    void reanalyseWithParametersStoresAndReanalysesTheSelection();
    void paramChangesListOnlyWhatChanged();
    void hoverPlaysAtRealSpeedAndStopsAtOnceOnLeave();
    void hoverStepsKeyposesByDefault();
    void screenshots();

private:
    qint64 idOf(const char* rel) const;
    std::unique_ptr<library::Library> second() const
    {
        return library::Library::open(m_root.toStdString());
    }
    std::vector<library::Library::Match> shown() const;
    void openClipAndWait(const char* rel);

    QTemporaryDir m_dir;
    QString m_root;
    std::unique_ptr<LibraryWindow> m_window;
};

void TestLibraryBrowse::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", probe);
    QStandardPaths::setTestModeEnabled(true);
    QSettings().clear();
    QVERIFY(m_dir.isValid());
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
    QSignalSpy opened(m_window.get(), &LibraryWindow::libraryOpened);
    QSignalSpy indexed(m_window.get(), &LibraryWindow::indexingFinished);
    m_window->openLibrary(m_root);
    QVERIFY(waitFor(opened, 30000));
    QVERIFY(waitFor(indexed, 180000));
    QCOMPARE(m_window->model()->rowCount(), int(std::size(kClips)));
}

void TestLibraryBrowse::init()
{
    m_window->showLibrary();
    m_window->setFilter(LibraryFilter {});
    m_window->setGridMode(true);
}

qint64 TestLibraryBrowse::idOf(const char* rel) const
{
    for (const library::ClipRow& r : m_window->model()->clips())
        if (r.relPath == rel)
            return r.id;
    qFatal("no clip %s", rel);
}

std::vector<library::Library::Match> TestLibraryBrowse::shown() const
{
    std::vector<library::Library::Match> out;
    for (const auto& r : m_window->similarView()->resultModel()->results())
        out.push_back(r.match);
    return out;
}

void TestLibraryBrowse::openClipAndWait(const char* rel)
{
    QSignalSpy opened(m_window.get(), &LibraryWindow::clipOpened);
    m_window->openClip(idOf(rel));
    QVERIFY(waitFor(opened, 60000));
}

void TestLibraryBrowse::similarOptionsLeaveOutTheClipKeepOnePerClipAndCount()
{
    SimilarOptionsBar* bar = m_window->similarOptions();
    bar->excludeBox()->setChecked(false);
    bar->bestBox()->setChecked(false);
    bar->countBox()->setValue(1000); // every keypose of the eight clips
    const qint64 query = idOf("bvh/07_01.bvh");
    const library::ClipRow row = *m_window->model()->clipById(query);
    const int frame = row.keyposes.at(1);
    m_window->findSimilar(query, frame, false);
    // Without options the query's clip takes many of the first places (issue 17's complaint).
    auto fromQuery = [&](const std::vector<library::Library::Match>& ms) {
        return std::count_if(ms.begin(), ms.end(), [&](const auto& m) { return m.clip == query; });
    };
    const auto plain = shown();
    QVERIFY(!plain.empty());
    QCOMPARE(plain.front().clip, query);
    QCOMPARE(fromQuery(plain), long(row.keyposes.size()));

    // Each box re-runs the search at once; the same as a second Library asked the same.
    const auto lib = second();
    bar->excludeBox()->setChecked(true);
    QCOMPARE(fromQuery(shown()), 0L);
    bar->bestBox()->setChecked(true);
    bar->countBox()->setValue(5);
    const auto best = shown();
    QCOMPARE(int(best.size()), 5);
    std::set<qint64> clips;
    for (const auto& m : best)
        clips.insert(m.clip);
    QCOMPARE(int(clips.size()), 5); // one per clip
    library::Library::SimilarOptions o;
    o.top = 5;
    o.excludeQueryClip = true;
    o.bestPerClip = true;
    const auto expected = lib->poses().similar(query, frame, o);
    QCOMPARE(best.size(), expected.size());
    for (size_t i = 0; i < best.size(); ++i) {
        QCOMPARE(best[i].clip, expected[i].clip);
        QCOMPARE(best[i].frame, expected[i].frame);
    }
}

void TestLibraryBrowse::similarOptionsAreRemembered()
{
    SimilarOptionsBar* bar = m_window->similarOptions();
    bar->excludeBox()->setChecked(true);
    bar->bestBox()->setChecked(false);
    bar->countBox()->setValue(17);
    SimilarOptionsBar fresh; // reads QSettings as the next window would
    QVERIFY(fresh.excludeBox()->isChecked());
    QVERIFY(!fresh.bestBox()->isChecked());
    QCOMPARE(fresh.countBox()->value(), 17);
    bar->bestBox()->setChecked(true);
    SimilarOptionsBar again;
    QVERIFY(again.bestBox()->isChecked());
}

void TestLibraryBrowse::filterBarFiltersTheResults()
{
    SimilarOptionsBar* bar = m_window->similarOptions();
    bar->excludeBox()->setChecked(false);
    bar->bestBox()->setChecked(false);
    bar->countBox()->setValue(1000);
    const qint64 query = idOf("bvh/05_20.bvh");
    const int frame = m_window->model()->clipById(query)->keyposes.at(0);
    m_window->findSimilar(query, frame, false);
    const auto all = shown();
    // The text filter "07_" while the results show: only 07_01, 07_02, 07_03 remain, in the
    // order of the unfiltered list (the second path: the full list filtered here).
    LibraryFilter f;
    f.text = QStringLiteral("07_");
    m_window->setFilter(f);
    const std::set<qint64> walks
        = { idOf("bvh/07_01.bvh"), idOf("bvh/07_02.bvh"), idOf("bvh/07_03.bvh") };
    std::vector<library::Library::Match> byHand;
    for (const auto& m : all)
        if (walks.count(m.clip))
            byHand.push_back(m);
    const auto filtered = shown();
    QVERIFY(!byHand.empty());
    QCOMPARE(filtered.size(), byHand.size());
    for (size_t i = 0; i < byHand.size(); ++i) {
        QCOMPARE(filtered[i].clip, byHand[i].clip);
        QCOMPARE(filtered[i].frame, byHand[i].frame);
    }
    // The filter widgets stay usable on the results page; clearing them brings all back.
    QVERIFY(m_window->findChild<QWidget*>(QStringLiteral("libraryFilterText"))->isEnabled());
    m_window->setFilter(LibraryFilter {});
    QCOMPARE(shown().size(), all.size());
}

void TestLibraryBrowse::notesAreStoredOnSaveAndCancelForgets()
{
    openClipAndWait("bvh/07_02.bvh");
    const qint64 id = idOf("bvh/07_02.bvh");
    QAction* notes = m_window->findChild<QAction*>(QStringLiteral("actionNotes"));
    QVERIFY(notes);
    QVERIFY(notes->isEnabled());
    QCOMPARE(notes->shortcut(), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_N));
    notes->trigger();
    NotesEditor* editor = m_window->notes();
    QVERIFY(editor && editor->isVisible());
    QCOMPARE(editor->clip(), id);
    QCOMPARE(editor->editor()->toPlainText(), QString());
    const QString text = QStringLiteral("Walk, left foot slides at 2 s — fix\nsecond line ✓");
    editor->editor()->setPlainText(text);
    QVERIFY(editor->isModified());
    QVERIFY(second()->clip(id)->note.empty()); // nothing stored while typing
    editor->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Save)->click();
    QVERIFY(!editor->isVisible());
    QCOMPARE(QString::fromStdString(second()->clip(id)->note), text);
    QCOMPARE(QString::fromStdString(m_window->model()->clipById(id)->note), text); // the tile

    // Cancel forgets what was typed; the stored note stays.
    notes->trigger();
    QCOMPARE(editor->editor()->toPlainText(), text);
    editor->editor()->setPlainText(QStringLiteral("not this"));
    editor->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Cancel)->click();
    QVERIFY(!editor->isVisible());
    QCOMPARE(QString::fromStdString(second()->clip(id)->note), text);
    notes->trigger();
    QCOMPARE(editor->editor()->toPlainText(), text);

    // Next clip with typed text: stored first (not interactive), the editor follows.
    editor->editor()->setPlainText(QStringLiteral("changed, then walked on"));
    QSignalSpy opened(m_window.get(), &LibraryWindow::clipOpened);
    m_window->nextClip();
    QVERIFY(waitFor(opened, 60000));
    QVERIFY(second()->clip(id)->note == "changed, then walked on");
    QCOMPARE(editor->clip(), m_window->currentClip());
    QVERIFY(editor->isVisible());
    m_window->showLibrary();
    QVERIFY(!editor->isVisible());
}

void TestLibraryBrowse::outsideNoteIsMergedAndTypedTextKept()
{
    openClipAndWait("bvh/08_01.bvh");
    const qint64 id = idOf("bvh/08_01.bvh");
    m_window->checkOutsideChanges(); // the stamp as it is now
    m_window->editNotes();
    NotesEditor* editor = m_window->notes();
    // Nobody typed: another writer's note is shown (the poll, as its timer runs it; a poll
    // still reading the rows of the last one waits for the next).
    auto poll = [&](const QString& until) {
        return QTest::qWaitFor([&] {
            m_window->checkOutsideChanges();
            return editor->editor()->toPlainText() == until
                || editor->statusLabel()->text().contains(until);
        }, 10000);
    };
    second()->setNote(id, "from a script");
    QVERIFY(poll(QStringLiteral("from a script")));
    QCOMPARE(editor->editor()->toPlainText(), QStringLiteral("from a script"));
    QVERIFY(!editor->isModified());
    // Typed here, then another writer: ours kept and said; Save stores ours.
    editor->editor()->setPlainText(QStringLiteral("mine"));
    second()->setNote(id, "theirs");
    QVERIFY(poll(QStringLiteral("theirs")));
    QCOMPARE(editor->editor()->toPlainText(), QStringLiteral("mine"));
    QVERIFY(editor->statusLabel()->isVisibleTo(editor));
    QVERIFY(editor->statusLabel()->text().contains(QStringLiteral("theirs")));
    QVERIFY(editor->save());
    QVERIFY(second()->clip(id)->note == "mine");
    editor->hide();
}

void TestLibraryBrowse::failedSaveKeepsTheTextAndSaysSo()
{
    int calls = 0;
    NotesEditor editor([&](qint64, const QString&) {
        ++calls;
        return QStringLiteral("database is locked");
    });
    editor.setInteractive(false);
    editor.edit(7, QStringLiteral("a.bvh"), QStringLiteral("old"));
    editor.show();
    editor.editor()->setPlainText(QStringLiteral("new text"));
    QVERIFY(!editor.save());
    QCOMPARE(calls, 1);
    QVERIFY(editor.isVisible());
    QCOMPARE(editor.editor()->toPlainText(), QStringLiteral("new text"));
    QVERIFY(editor.isModified());
    QVERIFY(editor.statusLabel()->text().contains(QStringLiteral("database is locked")));
    QVERIFY(editor.statusLabel()->text().contains(QStringLiteral("kept")));
}

void TestLibraryBrowse::clipWindowOfASingleFileHasNotesOff()
{
    MainWindow window;
    QAction* notes = window.findChild<QAction*>(QStringLiteral("actionNotes"));
    QVERIFY(notes);
    QVERIFY(!notes->isEnabled());
    QVERIFY(notes->toolTip().contains(QStringLiteral("library")));
}

void TestLibraryBrowse::reanalyseWithParametersStoresAndReanalysesTheSelection()
{
    const std::vector<qint64> chosen
        = { idOf("bvh/02_01.bvh"), idOf("bvh/09_01.bvh"), idOf("bvh/12_01.bvh") };
    const qint64 other = idOf("bvh/05_20.bvh");
    const std::vector<int> otherBefore = m_window->model()->clipById(other)->keyposes;
    std::map<qint64, std::vector<int>> before;
    for (qint64 id : chosen)
        before[id] = m_window->model()->clipById(id)->keyposes;
    QSignalSpy indexed(m_window.get(), &LibraryWindow::indexingFinished);
    int analysed = -1;
    const auto c = connect(m_window.get(), &LibraryWindow::indexingFinished, this,
        [&](const library::IndexSummary& s) { analysed = s.analysed; });
    QCOMPARE(m_window->reanalyseClips({ { "k", "1.2" }, { "fmax", "6" } }, chosen), 3);
    QVERIFY(m_window->isIndexing()); // in the background, the progress strip shown
    QVERIFY(waitFor(indexed, 180000));
    disconnect(c);
    QCOMPARE(analysed, 3); // exactly the three clips
    const auto lib = second();
    int changed = 0;
    for (qint64 id : chosen) {
        const Params p = lib->clipParams(id);
        QCOMPARE(p.k, 1.2);
        QCOMPARE(p.fmax, 6.0);
        // The tile's keyposes are analyze() of the file with those parameters, done here.
        const Analysis a = analyze(lib->load(id), p);
        QVERIFY(m_window->model()->clipById(id)->keyposes == a.keyposes);
        changed += a.keyposes != before[id];
    }
    QVERIFY(changed > 0); // k = 1.2 instead of 2.75 cuts the tree elsewhere
    QCOMPARE(lib->clipParams(other).k, Params {}.k);
    QVERIFY(m_window->model()->clipById(other)->keyposes == otherBefore);
    // A bad value stores nothing and says which clips.
    QCOMPARE(m_window->reanalyseClips({ { "k", "-1" } }, chosen), 0);
    QVERIFY(m_window->lastMessage().contains(QStringLiteral("3 of 3")));
    QCOMPARE(second()->clipParams(chosen[0]).k, 1.2);
    // The Selection menu offers it.
    m_window->grid()->selectionModel()->select(
        m_window->filterModel()->indexOfId(chosen[0]), QItemSelectionModel::ClearAndSelect);
    QMenu* menu = m_window->findChild<QMenu*>(QStringLiteral("menuSelection"));
    QVERIFY(menu);
    emit menu->aboutToShow(); // the menu fills itself as it opens
    QAction* entry = menu->findChild<QAction*>(QStringLiteral("actionBatchReanalyse"));
    QVERIFY(entry);
    QVERIFY(entry->text().contains(QStringLiteral("1 clip")));

    // The entry opens the parameters dialog once, on the first clip's values; what is changed
    // there (k 1.2 → 1.9) is stored for the clip and it is re-analysed.
    QString title;
    QTimer::singleShot(0, this, [&] {
        auto* dialog = qobject_cast<QDialog*>(QApplication::activeModalWidget());
        if (!dialog)
            return;
        title = dialog->windowTitle();
        for (QDoubleSpinBox* box : dialog->findChildren<QDoubleSpinBox*>())
            if (std::abs(box->value() - 1.2) < 1e-9) // k as stored for the clip
                box->setValue(1.9);
        dialog->accept();
    });
    QSignalSpy again(m_window.get(), &LibraryWindow::indexingFinished);
    entry->trigger();
    QCOMPARE(title, QStringLiteral("Re-analyse 1 Clip with Parameters"));
    QVERIFY(waitFor(again, 180000));
    QCOMPARE(second()->clipParams(chosen[0]).k, 1.9);
    QCOMPARE(second()->clipParams(chosen[0]).fmax, 6.0); // not changed in the dialog: kept
    QCOMPARE(second()->clipParams(chosen[1]).k, 1.2);    // not selected
}

void TestLibraryBrowse::paramChangesListOnlyWhatChanged()
{
    Params a, b;
    QVERIFY(paramChanges(a, b).empty());
    b.k = 3.5;
    b.leadIn = 0;
    const auto c = paramChanges(a, b);
    QCOMPARE(c.size(), size_t(2));
    QVERIFY(c[0].first == "k");
    QVERIFY2(c[0].second == "3.5", c[0].second.c_str());
    QVERIFY(c[1].first == "leadin");
    QVERIFY2(c[1].second == "off", c[1].second.c_str());
}

void TestLibraryBrowse::hoverPlaysAtRealSpeedAndStopsAtOnceOnLeave()
{
    LibraryGridView* grid = m_window->grid();
    grid->setThumbSize(200); // the largest tiles
    m_window->setHoverPlays(true);
    QVERIFY(QSettings().value(QStringLiteral("library/hoverPlays")).toBool());
    QVERIFY(m_window->findChild<QAction*>(QStringLiteral("actionHoverPlays"))->isChecked());
    HoverPlayer* player = m_window->hoverPlayer();
    const int row = m_window->filterModel()->indexOfId(idOf("bvh/07_01.bvh")).row();
    const library::ClipRow clip = *m_window->model()->clipById(idOf("bvh/07_01.bvh"));
    QSignalSpy frames(player, &HoverPlayer::frameReady);
    QElapsedTimer clock;
    clock.start();
    grid->hoverAt(row, 0.5);
    QCOMPARE(grid->hoveredKeypose(), -1); // playing, not stepping
    QVERIFY(player->isPlaying());
    QVERIFY(waitFor(frames, 20000, 3));
    const qint64 firstAt = clock.elapsed();
    const int firstFrame = player->frame();
    const int firstDelivered = player->delivered();
    // Some frames later (a condition, not a fixed wait): enough to see the clip advance.
    QVERIFY(QTest::qWaitFor([&] { return player->delivered() >= firstDelivered + 12; }, 20000));
    const int delivered = player->delivered();
    const qint64 lastAt = clock.elapsed();
    const int lastFrame = player->frame();
    QVERIFY(!player->image().isNull());
    QCOMPARE(player->image().size(), QSize(200, 200) * grid->devicePixelRatioF());
    // Real speed: the frames advanced as the clip's rate says over the wait (looped), within
    // what one render behind can lag (≤ 0.25 s at this size).
    const int frameCount = clip.frames;
    const double expected = (lastAt - firstAt) / 1000.0 * clip.fps;
    const double seen = std::fmod(lastFrame - firstFrame + frameCount, frameCount);
    double off = std::abs(seen - std::fmod(expected, frameCount));
    off = std::min(off, frameCount - off); // on the loop
    QVERIFY2(off < 0.25 * clip.fps + 2,
        qPrintable(QStringLiteral("advanced %1 frames, expected %2").arg(seen).arg(expected)));
    qInfo("hover playback at 200 px: %d frames in %.2f s (%.1f fps)", delivered,
        clock.elapsed() / 1000.0, delivered * 1000.0 / clock.elapsed());
    QVERIFY(delivered >= 5);

    // Leave: nothing more reaches the tile, whatever the worker was drawing.
    grid->hoverAt(-1, 0);
    QVERIFY(!player->isPlaying());
    QVERIFY(player->image().isNull());
    const int before = player->delivered();
    frames.clear();
    QTest::qWait(600);
    QCOMPARE(player->delivered(), before);
    for (const QList<QVariant>& f : frames)
        QCOMPARE(f.at(1).toInt(), -1); // only the "stopped" repaint, never a frame
    m_window->setHoverPlays(false);
    QVERIFY(!QSettings().value(QStringLiteral("library/hoverPlays")).toBool());
}

void TestLibraryBrowse::hoverStepsKeyposesByDefault()
{
    QSettings().remove(QStringLiteral("library/hoverPlays"));
    LibraryWindow fresh;
    QVERIFY(!fresh.findChild<QAction*>(QStringLiteral("actionHoverPlays"))->isChecked());
    QVERIFY(fresh.findChild<QAction*>(QStringLiteral("actionHoverSteps"))->isChecked());
    m_window->setHoverPlays(false);
    const int row = m_window->filterModel()->indexOfId(idOf("bvh/07_01.bvh")).row();
    m_window->grid()->hoverAt(row, 0.9);
    QVERIFY(m_window->grid()->hoveredKeypose() >= 0);
    QVERIFY(!m_window->hoverPlayer()->isPlaying());
    m_window->grid()->hoverAt(-1, 0);
}

void TestLibraryBrowse::screenshots()
{
    const QString dir = qEnvironmentVariable("KEYPOSE_BROWSE_SCREENSHOTS");
    if (dir.isEmpty())
        QSKIP("KEYPOSE_BROWSE_SCREENSHOTS not set");
    m_window->grid()->setThumbSize(120);
    SimilarOptionsBar* bar = m_window->similarOptions();
    bar->excludeBox()->setChecked(true);
    bar->bestBox()->setChecked(true);
    bar->countBox()->setValue(12);
    const qint64 query = idOf("bvh/07_01.bvh");
    m_window->findSimilar(query, m_window->model()->clipById(query)->keyposes.at(1), false);
    QTest::qWaitFor([&] { return m_window->thumbnails()->queued() == 0; }, 20000);
    QTest::qWait(1500);
    QVERIFY(m_window->grab().save(QDir(dir).filePath(QStringLiteral("similar-options.png"))));
    openClipAndWait("bvh/07_03.bvh");
    m_window->editNotes();
    NotesEditor* editor = m_window->notes();
    editor->editor()->setPlainText(QStringLiteral(
        "Slow walk, CMU subject 7.\nFeet slide a little after 3 s: keep for the slow set only."));
    editor->move(m_window->geometry().center() - QPoint(230, 150));
    QTest::qWait(1500);
    const QRect area = m_window->frameGeometry().united(editor->frameGeometry());
    QVERIFY(m_window->screen()->grabWindow(0, area.x(), area.y(), area.width(), area.height())
                .save(QDir(dir).filePath(QStringLiteral("notes-editor.png"))));
    editor->save();
    editor->hide();
}

QTEST_MAIN(TestLibraryBrowse)
#include "test_library_browse.moc"
