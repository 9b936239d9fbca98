// The edits store without a window (QT_QPA_PLATFORM=offscreen, label "ui"): where a clip's
// edits go (beside it, or the per-user store when its folder is not writable, keyed by the
// absolute path), that saving happens after push() returned and never inside it, and what a
// failed save does. The document holds a real clip's analysis (bvh/07_01.bvh).
#include "core/formats/clip_loader.h"
#include "core/keypose/edits.h"
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "ui/commands/keypose_commands.h"
#include "ui/models/keypose_document.h"
#include "ui/session/edits_store.h"

#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>
#include <stdexcept>
#include <unistd.h>

using namespace keypose;
using namespace keypose::ui;

namespace {

// A backend that fails while `failing` is set and counts its writes (the library's database
// backend will plug in the same way).
class MemoryBackend : public EditsBackend {
public:
    QString location(const QString& clip) const override { return "memory:" + clip; }
    bool isFallback(const QString&) const override { return false; }
    KeyposeEdits load(const QString& clip) const override { return stored.value(clip); }
    void save(const QString& clip, const std::string&, const EditChanges& changes) override
    {
        ++writes;
        if (failing)
            throw std::runtime_error("disk full");
        applyChanges(stored[clip], changes);
        lastChanges = changes;
    }
    EditChanges lastChanges;
    QMap<QString, KeyposeEdits> stored;
    bool failing = false;
    int writes = 0;
};

// A document on a real clip whose store writes to a MemoryBackend.
struct MemoryFixture {
    MemoryFixture(std::shared_ptr<const Clip> clip, std::shared_ptr<const Analysis> analysis)
        : store(&doc)
    {
        store.setBackend(std::unique_ptr<EditsBackend>(backend));
        store.open("clip.bvh", "clip.bvh", nullptr);
        doc.reset(std::move(clip), std::move(analysis), {});
    }
    KeyposeDocument doc;
    MemoryBackend* backend = new MemoryBackend; // owned by the store
    EditsStore store;
};

} // namespace

class TestEditsStore : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void sidecarBesideAWritableClip();
    void perUserStoreForAReadOnlyFolder();
    void realReadOnlyFolder();
    void savesAfterPushNotInsideIt();
    void failedSaveKeepsTheEditAndRetries();
    void savesOnlyTheChangedFrames();
    void outsideChangesMergedNotErased();
    void sidecarKeepsAnotherWritersFrames();

private:
    std::shared_ptr<const Clip> m_clip;
    std::shared_ptr<const Analysis> m_analysis;
    QString m_source;
};

void TestEditsStore::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    m_source = source;
    m_clip = std::make_shared<Clip>(loadClip(source.toStdString()));
    m_analysis = std::make_shared<Analysis>(analyze(*m_clip));
    QVERIFY(m_analysis->keyposes.size() >= 2);
}

void TestEditsStore::sidecarBesideAWritableClip()
{
    QTemporaryDir dir, perUser;
    const QString clip = dir.filePath("07_01.bvh");
    SidecarBackend backend(perUser.path(), [](const QString&) { return true; });
    QCOMPARE(backend.location(clip), QString::fromStdString(sidecarPath(clip.toStdString())));
    QVERIFY(!backend.isFallback(clip));
    KeyposeEdits edits;
    edits.overrides = { { 12, true }, { 40, false } };
    backend.save(clip, "07_01.bvh", editChanges({}, edits));
    // Read back by the engine's own reader, not the backend.
    QCOMPARE(loadEdits(sidecarPath(clip.toStdString())), edits);
    QCOMPARE(backend.load(clip), edits);
    QVERIFY(QDir(perUser.path()).isEmpty());
}

void TestEditsStore::perUserStoreForAReadOnlyFolder()
{
    QTemporaryDir dir, perUser;
    QVERIFY(QDir(dir.path()).mkpath("a") && QDir(dir.path()).mkpath("b"));
    const QString clipA = dir.filePath("a/walk.bvh"), clipB = dir.filePath("b/walk.bvh");
    const QString root = perUser.filePath("edits");
    // Tests run as root, for whom every folder is writable: the probe says which are not.
    SidecarBackend backend(root,
        [&](const QString& folder) { return !folder.endsWith("/a") && !folder.endsWith("/b"); });
    QVERIFY(backend.isFallback(clipA));
    QVERIFY(backend.location(clipA).startsWith(root + "/"));
    QVERIFY(backend.location(clipA) != backend.location(clipB)); // keyed by the absolute path

    // A sidecar shipped beside the read-only clip is read until the first save.
    KeyposeEdits shipped;
    shipped.overrides = { { 7, true } };
    saveEdits(sidecarPath(clipA.toStdString()), "walk.bvh", shipped);
    QCOMPARE(backend.load(clipA), shipped);

    KeyposeEdits mine;
    mine.overrides = { { 7, true }, { 90, false } };
    backend.save(clipA, "walk.bvh", editChanges(shipped, mine));
    QCOMPARE(loadEdits(backend.location(clipA).toStdString()), mine);
    QCOMPARE(loadEdits(sidecarPath(clipA.toStdString())), shipped); // the clip's folder untouched
    QCOMPARE(backend.load(clipA), mine);
    QVERIFY(backend.load(clipB).empty());
}

// The same without a probe, on a folder that really is read-only: run as an unprivileged user
// (root writes anywhere). ctest runs it so, under setpriv, as keypose_ui_edits_store_unprivileged.
void TestEditsStore::realReadOnlyFolder()
{
    if (geteuid() == 0)
        QSKIP("root ignores permissions; keypose_ui_edits_store_unprivileged runs this as nobody");
    QTemporaryDir dir, perUser;
    const QString clip = dir.filePath("07_01.bvh");
    QVERIFY(QFile::copy(m_source, clip));
    QVERIFY(QFile::setPermissions(
        dir.path(), QFile::ReadOwner | QFile::ExeOwner | QFile::ReadOther | QFile::ExeOther));
    SidecarBackend backend(perUser.filePath("edits"));
    KeyposeDocument doc;
    EditsStore store(&doc);
    store.setBackend(std::make_unique<SidecarBackend>(perUser.filePath("edits")));
    QVERIFY(store.open(clip, "07_01.bvh", nullptr).empty());
    doc.reset(m_clip, m_analysis, {});
    QVERIFY(store.isFallback());
    QSignalSpy saved(&store, &EditsStore::saved);
    QSignalSpy failed(&store, &EditsStore::saveFailed);
    const int frame = m_analysis->keyposes.front();
    doc.undoStack()->push(new SetKeyposeCommand(&doc, frame, false));
    QVERIFY(saved.wait(2000));
    QVERIFY(failed.isEmpty());
    QVERIFY(!QFileInfo::exists(QString::fromStdString(sidecarPath(clip.toStdString()))));
    QCOMPARE(loadEdits(backend.perUserPath(clip).toStdString()).overrides,
        (std::map<int, bool> { { frame, false } }));
    QFile::setPermissions(dir.path(), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
}

void TestEditsStore::savesAfterPushNotInsideIt()
{
    KeyposeDocument doc;
    auto* backend = new MemoryBackend;
    EditsStore store(&doc);
    store.setBackend(std::unique_ptr<EditsBackend>(backend));
    QVERIFY(store.open("clip.bvh", "clip.bvh", nullptr).empty());
    doc.reset(m_clip, m_analysis, {});
    QSignalSpy saved(&store, &EditsStore::saved);
    int writesInPush = -1;
    QObject::connect(
        &doc, &KeyposeDocument::editsChanged, &store, [&] { writesInPush = backend->writes; });
    const int frame = m_analysis->keyposes.front();
    doc.undoStack()->push(new SetKeyposeCommand(&doc, frame, false));
    QCOMPARE(writesInPush, 0); // nothing written inside redo()
    QCOMPARE(backend->writes, 0); // nor before push() returned
    QVERIFY(store.hasUnsavedEdits());
    QVERIFY(saved.wait(2000));
    QCOMPARE(backend->writes, 1);
    QCOMPARE(
        backend->stored.value("clip.bvh").overrides, (std::map<int, bool> { { frame, false } }));
    QCOMPARE(doc.undoStack()->cleanIndex(), doc.undoStack()->index()); // clean is now
    QVERIFY(!store.hasUnsavedEdits());
    doc.undoStack()->undo();
    QVERIFY(saved.wait(2000));
    QVERIFY(backend->stored.value("clip.bvh").empty());
    QCOMPARE(doc.undoStack()->cleanIndex(), 0);
}

void TestEditsStore::failedSaveKeepsTheEditAndRetries()
{
    MemoryFixture f(m_clip, m_analysis);
    KeyposeDocument& doc = f.doc;
    MemoryBackend* backend = f.backend;
    EditsStore& store = f.store;
    QSignalSpy failed(&store, &EditsStore::saveFailed);
    QSignalSpy saved(&store, &EditsStore::saved);
    backend->failing = true;
    const int first = m_analysis->keyposes[0], second = m_analysis->keyposes[1];
    doc.undoStack()->push(new SetKeyposeCommand(&doc, first, false));
    QVERIFY(failed.wait(2000));
    QCOMPARE(failed.first().first().toString(), QStringLiteral("disk full"));
    QVERIFY(!doc.isKeypose(first)); // kept in memory
    QVERIFY(store.hasUnsavedEdits());
    QCOMPARE(store.lastError(), QStringLiteral("disk full"));
    QVERIFY(!store.flush()); // a close or an open would have to ask
    // The next edit retries, and once the disk takes it everything is stored.
    backend->failing = false;
    doc.undoStack()->push(new SetKeyposeCommand(&doc, second, false));
    QVERIFY(saved.wait(2000));
    QCOMPARE(backend->stored.value("clip.bvh").overrides,
        (std::map<int, bool> { { first, false }, { second, false } }));
    QVERIFY(store.lastError().isEmpty());
    QVERIFY(store.flush());
}

// Issue 14: what is written is the frames this store changed, never the whole set.
void TestEditsStore::savesOnlyTheChangedFrames()
{
    MemoryFixture f(m_clip, m_analysis);
    KeyposeDocument& doc = f.doc;
    MemoryBackend* backend = f.backend;
    EditsStore& store = f.store;
    QSignalSpy saved(&store, &EditsStore::saved);
    const int first = m_analysis->keyposes[0], second = m_analysis->keyposes[1];
    doc.undoStack()->push(new SetKeyposeCommand(&doc, first, false));
    QVERIFY(saved.wait(2000));
    doc.undoStack()->push(new SetKeyposeCommand(&doc, second, false));
    QVERIFY(saved.wait(2000));
    QCOMPARE(backend->lastChanges, (EditChanges { { second, false } }));
    doc.undoStack()->undo();
    QVERIFY(saved.wait(2000));
    QCOMPARE(backend->lastChanges, (EditChanges { { second, std::nullopt } }));
}

// Another writer changes the stored edits: mergeOutside brings its frames into the document,
// keeps this store's unsaved ones, and the next save does not erase the other writer's.
void TestEditsStore::outsideChangesMergedNotErased()
{
    MemoryFixture f(m_clip, m_analysis);
    KeyposeDocument& doc = f.doc;
    MemoryBackend* backend = f.backend;
    EditsStore& store = f.store;
    QSignalSpy saved(&store, &EditsStore::saved);
    const std::vector<int>& k = m_analysis->keyposes;
    QVERIFY(k.size() >= 3);
    // `both`: not a keypose; added outside and here (a two-state frame can only agree or be
    // undone — the last writer wins, docs/library.md).
    const int mine = k[0], theirs = k[1], both = (k[1] + k[2]) / 2;
    doc.undoStack()->push(new SetKeyposeCommand(&doc, mine, false));
    QVERIFY(saved.wait(2000));
    // Outside: removes `theirs`, adds `both`; this store adds `both` too, not yet saved (its
    // save is queued on a 0 ms timer: the merge comes first, as a poll tick may).
    applyChanges(backend->stored["clip.bvh"], { { theirs, false }, { both, true } });
    doc.undoStack()->push(new SetKeyposeCommand(&doc, both, true));
    const std::set<int> changed = store.mergeOutside();
    QCOMPARE(changed, (std::set<int> { theirs })); // `both` keeps this store's value
    QVERIFY(!doc.isKeypose(mine) && !doc.isKeypose(theirs) && doc.isKeypose(both));
    // `both` is stored already, with this store's value: nothing left to write.
    QVERIFY(!store.hasUnsavedEdits());
    QVERIFY(store.flush());
    // Stored: this store's two frames and the other writer's one; `both` by the last writer.
    KeyposeEdits expected;
    setKeypose(expected, k, mine, false);
    setKeypose(expected, k, theirs, false);
    setKeypose(expected, k, both, true);
    QCOMPARE(backend->stored.value("clip.bvh"), expected);
    // Undo of this store's first edit brings `mine` back and leaves `theirs` alone.
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    QVERIFY(store.flush());
    QVERIFY(doc.isKeypose(mine) && !doc.isKeypose(theirs));
    QCOMPARE(backend->stored.value("clip.bvh").overrides,
        (std::map<int, bool> { { theirs, false } }));
    QVERIFY(store.mergeOutside().empty()); // nothing new outside
}

// The sidecar backend reads the file as it is now before writing its changes.
void TestEditsStore::sidecarKeepsAnotherWritersFrames()
{
    QTemporaryDir dir, perUser;
    const QString clip = dir.filePath("07_01.bvh");
    SidecarBackend backend(perUser.path(), [](const QString&) { return true; });
    backend.save(clip, "07_01.bvh", { { 12, true } });
    // Another writer (a second window) adds 30 to the file.
    KeyposeEdits other = loadEdits(sidecarPath(clip.toStdString()));
    other.overrides[30] = false;
    saveEdits(sidecarPath(clip.toStdString()), "07_01.bvh", other);
    backend.save(clip, "07_01.bvh", { { 40, true }, { 12, std::nullopt } });
    QCOMPARE(loadEdits(sidecarPath(clip.toStdString())).overrides,
        (std::map<int, bool> { { 30, false }, { 40, true } }));
}

QTEST_MAIN(TestEditsStore)
#include "test_edits_store.moc"
