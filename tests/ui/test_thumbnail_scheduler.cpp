// The thumbnail scheduler's workers (ui/library/thumbnail_scheduler) on real clips: with two
// workers the keys are still taken in the order asked (the visible tiles first), every key is
// delivered once, `idle` comes after the last delivery, and the two render at the same time.
// Needs a GL context: run under Xvfb (label "gl").
#include "tests/qt_test_support.h"
#include "ui/library/library_grid.h"
#include "ui/library/thumbnail_scheduler.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QApplication>
#include <QSignalSpy>
#include <QThread>
#include <QtTest>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>

using namespace keypose;
using namespace keypose::ui;

namespace {

const char* const kClips[] = { "bvh/07_01.bvh", "bvh/02_01.bvh", "bvh/05_20.bvh",
    "bvh/08_01.bvh", "asf-amc/07_05.amc" };

ThumbnailScheduler::Source sourceFor(const std::map<std::int64_t, QString>& paths)
{
    ThumbnailScheduler::Source source;
    source.clipPath = [paths](std::int64_t id) {
        const auto it = paths.find(id);
        return it == paths.end() ? QString() : it->second;
    };
    return source;
}

}  // namespace

class TestThumbnailScheduler : public QObject {
    Q_OBJECT
private slots:
    void twoWorkersTakeInOrderAndDeliverEachKeyOnce();
    void twoWorkersRenderAtTheSameTime();
    void newSizeShowsTheOldUntilItsOwnArrives();
    void lateThumbnailsOfAnOldSizeAreDropped();
};

void TestThumbnailScheduler::twoWorkersTakeInOrderAndDeliverEachKeyOnce()
{
    std::map<std::int64_t, QString> paths;
    for (std::int64_t i = 0; i < std::int64_t(std::size(kClips)); ++i) {
        const QString p = QDir(test::mocapDir()).filePath(QString::fromLatin1(kClips[i]));
        if (!QFileInfo::exists(p)) {
            if (test::inCi())
                QFAIL(qPrintable(QStringLiteral("missing real clip %1").arg(p)));
            QSKIP(qPrintable(QStringLiteral("missing real clip %1").arg(p)));
        }
        paths[i + 1] = p;
    }
    ThumbnailScheduler::Source source = sourceFor(paths);
    std::mutex mutex;
    std::vector<ThumbnailKey> taken;
    source.taken = [&](std::int64_t clip, int frame) {
        std::lock_guard lock(mutex);
        taken.push_back({ clip, frame });
    };
    ThumbnailScheduler scheduler(source, 96, QSize(TileLayout::kDefaultThumb, TileLayout::kDefaultThumb), 1.0,
                                 nullptr, 2);
    QCOMPARE(scheduler.workerCount(), 2);
    // Clips 1 and 3 twice in a row (one worker takes both), clip 2 twice apart, an unknown
    // clip (99) that fails, and a duplicate that is asked once.
    const std::vector<ThumbnailKey> wanted = { { 1, 0 }, { 1, 10 }, { 2, 0 }, { 3, 5 }, { 3, 20 },
        { 99, 0 }, { 4, 0 }, { 2, 30 }, { 5, 3 }, { 4, 0 } };
    std::vector<ThumbnailKey> expected(wanted.begin(), wanted.end() - 1);
    QSignalSpy ready(&scheduler, &ThumbnailScheduler::ready);
    int readyAtIdle = -1;
    connect(&scheduler, &ThumbnailScheduler::idle, this, [&] {
        if (readyAtIdle < 0)
            readyAtIdle = int(ready.count());
    });
    scheduler.request(wanted);
    QVERIFY(QTest::qWaitFor([&] { return readyAtIdle >= 0; }, 120000));
    {
        std::lock_guard lock(mutex);
        QCOMPARE(int(taken.size()), int(expected.size()));
        for (size_t i = 0; i < expected.size(); ++i)
            QVERIFY2(taken[i] == expected[i], qPrintable(QStringLiteral("key %1").arg(i)));
    }
    // Every key of a known clip delivered once, all before `idle`.
    const int good = int(expected.size()) - 1;
    QCOMPARE(readyAtIdle, good);
    QCOMPARE(scheduler.renderedCount(), good);
    std::set<std::pair<qint64, int>> delivered;
    for (const QList<QVariant>& r : ready)
        delivered.insert({ r.at(0).toLongLong(), r.at(1).toInt() });
    QCOMPARE(int(delivered.size()), good);
    for (const ThumbnailKey& k : expected) {
        if (k.clip == 99)
            continue;
        QVERIFY(delivered.count({ k.clip, k.frame }) == 1);
        const QPixmap* p = scheduler.find(k);
        QVERIFY(p && !p->isNull());
    }
    QVERIFY(scheduler.failed(99));
}

void TestThumbnailScheduler::twoWorkersRenderAtTheSameTime()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    ThumbnailScheduler::Source source = sourceFor({ { 1, path }, { 2, path } });
    // The first worker to look in the cache waits there until another thread looks too: with
    // a single worker it would wait out the timeout.
    std::mutex mutex;
    std::condition_variable cv;
    std::vector<QString> threads;
    bool together = false;
    source.load = [&](std::int64_t, int, int) -> std::optional<QByteArray> {
        std::unique_lock lock(mutex);
        threads.push_back(QThread::currentThread()->objectName());
        if (threads.size() == 1)
            together = cv.wait_for(lock, std::chrono::seconds(30),
                                   [&] { return threads.size() > 1; });
        cv.notify_all();
        return std::nullopt;
    };
    ThumbnailScheduler scheduler(source, 96, QSize(TileLayout::kDefaultThumb, TileLayout::kDefaultThumb), 1.0,
                                 nullptr, 2);
    QSignalSpy idle(&scheduler, &ThumbnailScheduler::idle);
    scheduler.request({ { 1, 0 }, { 2, 10 } });
    QVERIFY(QTest::qWaitFor([&] { return !idle.isEmpty(); }, 120000));
    std::lock_guard lock(mutex);
    QVERIFY(together);
    QCOMPARE(int(threads.size()), 2);
    QVERIFY(threads[0] != threads[1]);
    QCOMPARE(scheduler.renderedCount(), 2);
}

namespace {

// A cache database stand-in: PNGs by (clip, frame, size), shared with the worker threads.
struct FakeStore {
    std::mutex mutex;
    std::map<std::tuple<std::int64_t, int, int>, QByteArray> pngs;
    void attach(ThumbnailScheduler::Source& source)
    {
        source.load = [this](std::int64_t c, int f, int size) -> std::optional<QByteArray> {
            std::lock_guard lock(mutex);
            const auto it = pngs.find({c, f, size});
            return it == pngs.end() ? std::nullopt : std::optional<QByteArray>(it->second);
        };
        source.store = [this](std::int64_t c, int f, int size, const QByteArray& png) {
            std::lock_guard lock(mutex);
            pngs[{c, f, size}] = png;
        };
    }
    bool has(std::int64_t c, int f, int size)
    {
        std::lock_guard lock(mutex);
        return pngs.count({c, f, size}) > 0;
    }
    void drop(std::int64_t c, int f, int size)
    {
        std::lock_guard lock(mutex);
        pngs.erase({c, f, size});
    }
};

QSize shownSize(const QPixmap* p)
{
    return p ? (QSizeF(p->size()) / p->devicePixelRatio()).toSize() : QSize();
}

}  // namespace

// Issue 17: the tile size changes. Until the new size's thumbnail arrives the tile draws the old
// one (findNearest); a large size starts from the stored small picture, then renders; a small
// size takes a stored large picture without rendering.
void TestThumbnailScheduler::newSizeShowsTheOldUntilItsOwnArrives()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    ThumbnailScheduler::Source source = sourceFor({{1, path}});
    FakeStore store;
    store.attach(source);
    ThumbnailScheduler scheduler(source, 160, QSize(76, 76), 1.0, nullptr, 1);
    QSignalSpy ready(&scheduler, &ThumbnailScheduler::ready);
    QSignalSpy idle(&scheduler, &ThumbnailScheduler::idle);
    auto settle = [&] {
        idle.clear();
        return QTest::qWaitFor([&] { return !idle.isEmpty(); }, 120000);
    };
    scheduler.request({{1, 0}});
    QVERIFY(settle());
    QCOMPARE(shownSize(scheduler.find({1, 0})), QSize(76, 76));
    QCOMPARE(scheduler.renderedCount(), 1);
    QVERIFY(store.has(1, 0, 160));

    // Larger: nothing of the new size yet, the old one stays drawable.
    QCOMPARE(ThumbnailScheduler::renderSizeFor(200, 1.0), 320);
    scheduler.setSizes(320, QSize(200, 200));
    QVERIFY(!scheduler.find({1, 0}));
    QCOMPARE(shownSize(scheduler.findNearest({1, 0})), QSize(76, 76));
    ready.clear();
    scheduler.request({{1, 0}});
    QVERIFY(settle());
    // Two deliveries: the stored 160 px scaled up first, then the 320 px render.
    QCOMPARE(int(ready.count()), 2);
    QCOMPARE(scheduler.renderedCount(), 2);
    QVERIFY(store.has(1, 0, 320));
    QCOMPARE(shownSize(scheduler.find({1, 0})), QSize(200, 200));

    // Smaller again, with only the large picture stored: scaled down, not rendered.
    store.drop(1, 0, 160);
    QCOMPARE(ThumbnailScheduler::renderSizeFor(64, 1.0), 160);
    scheduler.setSizes(160, QSize(64, 64));
    QCOMPARE(shownSize(scheduler.findNearest({1, 0})), QSize(200, 200));
    scheduler.request({{1, 0}});
    QVERIFY(settle());
    QCOMPARE(scheduler.renderedCount(), 2);
    QCOMPARE(shownSize(scheduler.find({1, 0})), QSize(64, 64));
}

void TestThumbnailScheduler::lateThumbnailsOfAnOldSizeAreDropped()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    ThumbnailScheduler::Source source = sourceFor({{1, path}});
    // The worker is held inside its cache look-up until the size has changed.
    std::mutex mutex;
    std::condition_variable cv;
    bool inside = false, release = false;
    source.load = [&](std::int64_t, int, int) -> std::optional<QByteArray> {
        std::unique_lock lock(mutex);
        inside = true;
        cv.notify_all();
        cv.wait_for(lock, std::chrono::seconds(60), [&] { return release; });
        return std::nullopt;
    };
    ThumbnailScheduler scheduler(source, 160, QSize(76, 76), 1.0, nullptr, 1);
    QSignalSpy ready(&scheduler, &ThumbnailScheduler::ready);
    QSignalSpy idle(&scheduler, &ThumbnailScheduler::idle);
    scheduler.request({{1, 0}});
    {
        std::unique_lock lock(mutex);
        QVERIFY(cv.wait_for(lock, std::chrono::seconds(60), [&] { return inside; }));
    }
    scheduler.setSizes(320, QSize(200, 200));
    {
        std::lock_guard lock(mutex);
        release = true;
    }
    cv.notify_all();
    QVERIFY(QTest::qWaitFor([&] { return !idle.isEmpty(); }, 120000));
    QTest::qWait(50);  // any queued delivery has run
    QCOMPARE(scheduler.renderedCount(), 1);  // it was made ...
    QCOMPARE(int(ready.count()), 0);         // ... for the old size, and dropped
    QVERIFY(!scheduler.find({1, 0}));
}

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QApplication app(argc, argv);
    TestThumbnailScheduler test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_thumbnail_scheduler.moc"

