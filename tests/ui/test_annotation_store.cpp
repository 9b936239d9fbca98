// The annotation store without a window (QT_QPA_PLATFORM=offscreen, label "ui"): where a clip's
// edits and ground truth go (its folder home: beside it, or the per-user store when its folder
// is not writable, keyed by the absolute path; an older Keypose's SHA-1-named files read and
// migrated), that saving happens after push() returned and never inside it, and what a failed
// save does. The document holds a real clip's analysis (bvh/07_01.bvh).
#include "core/clipdata/folder_home.h"
#include "core/evaluation/truth.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/edits.h"
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "ui/commands/keypose_commands.h"
#include "ui/commands/truth_commands.h"
#include "ui/models/keypose_document.h"
#include "ui/session/annotation_store.h"

#include <QCryptographicHash>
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

// A home that fails while `failing` is set and counts its writes (the library's home plugs in
// the same way).
class MemoryHome : public ClipHome {
public:
    Clip load(const ClipRef&, const Params&) const override { throw std::runtime_error("no file"); }
    Params params(const ClipRef&) const override { return {}; }
    std::optional<Analysis> cachedAnalysis(const ClipRef&, const Params&) const override
    {
        return std::nullopt;
    }
    std::string location(const ClipRef& ref, AnnotationKind) const override
    {
        return "memory:" + ref.path;
    }
    bool isFallback(const ClipRef&, AnnotationKind) const override { return false; }
    KeyposeEdits edits(const ClipRef& ref) const override
    {
        return stored.value(QString::fromStdString(ref.path));
    }
    void changeEdits(const ClipRef& ref, const EditChanges& changes) override
    {
        ++writes;
        if (failing)
            throw std::runtime_error("disk full");
        applyChanges(stored[QString::fromStdString(ref.path)], changes);
        lastChanges = changes;
    }
    std::optional<GroundTruth> truth(const ClipRef&) const override { return storedTruth; }
    void changeTruth(const ClipRef&, const std::optional<GroundTruth>& base,
        const std::optional<GroundTruth>& local) override
    {
        ++truthWrites;
        if (failing)
            throw std::runtime_error("disk full");
        storedTruth = mergeTruth(base, local, storedTruth);
    }
    std::string note(const ClipRef&) const override { return {}; }
    void setNote(const ClipRef&, const std::string&) override { }
    std::shared_ptr<RoleMappingStore> roleMappings() const override { return nullptr; }
    std::uint64_t userDataStamp() const override { return 0; }

    EditChanges lastChanges;
    QMap<QString, KeyposeEdits> stored;
    std::optional<GroundTruth> storedTruth;
    bool failing = false;
    int writes = 0;
    int truthWrites = 0;
};

// A document on a real clip whose store writes to a MemoryHome.
struct MemoryFixture {
    MemoryFixture(std::shared_ptr<const Clip> clip, std::shared_ptr<const Analysis> analysis)
        : store(&doc)
    {
        store.setHome(home);
        store.open(ClipRef { "clip.bvh" }, nullptr);
        doc.reset(std::move(clip), std::move(analysis), {});
    }
    KeyposeDocument doc;
    std::shared_ptr<MemoryHome> home = std::make_shared<MemoryHome>();
    MemoryHome* backend = home.get();
    AnnotationStore store;
};

FolderHome folderHome(const QString& perUserRoot, std::function<bool(const std::string&)> writable,
    QString legacyRoot = {})
{
    FolderHomeOptions options;
    options.perUserRoot = perUserRoot.toStdString();
    options.writable = std::move(writable);
    if (!legacyRoot.isEmpty())
        options.legacyPath = [legacyRoot](const std::string& clip, AnnotationKind kind) {
            return legacyAnnotationPath(QString::fromStdString(clip), kind,
                legacyRoot + (kind == AnnotationKind::Edits ? "/edits" : "/truth"))
                .toStdString();
        };
    return FolderHome(std::move(options));
}

bool always(const std::string&)
{
    return true;
}

} // namespace

class TestAnnotationStore : public QObject {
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
    void sha1FilesOfAnOlderKeyposeAreMigrated();
    void oneStoreWritesBothKinds();

private:
    std::shared_ptr<const Clip> m_clip;
    std::shared_ptr<const Analysis> m_analysis;
    QString m_source;
};

void TestAnnotationStore::initTestCase()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    m_source = source;
    m_clip = std::make_shared<Clip>(loadClip(source.toStdString()));
    m_analysis = std::make_shared<Analysis>(analyze(*m_clip));
    QVERIFY(m_analysis->keyposes.size() >= 2);
}

void TestAnnotationStore::sidecarBesideAWritableClip()
{
    QTemporaryDir dir, perUser;
    const QString clip = dir.filePath("07_01.bvh");
    FolderHome backend = folderHome(perUser.path(), always);
    const ClipRef ref { clip.toStdString() };
    QCOMPARE(backend.location(ref, AnnotationKind::Edits), sidecarPath(clip.toStdString()));
    QCOMPARE(backend.location(ref, AnnotationKind::Truth), truthPathFor(clip.toStdString()));
    QVERIFY(!backend.isFallback(ref, AnnotationKind::Edits));
    KeyposeEdits edits;
    edits.overrides = { { 12, true }, { 40, false } };
    backend.changeEdits(ref, editChanges({}, edits));
    // Read back by the engine's own reader, not the home.
    QCOMPARE(loadEdits(sidecarPath(clip.toStdString())), edits);
    QCOMPARE(backend.edits(ref), edits);
    QVERIFY(QDir(perUser.path()).isEmpty());
}

void TestAnnotationStore::perUserStoreForAReadOnlyFolder()
{
    QTemporaryDir dir, perUser;
    QVERIFY(QDir(dir.path()).mkpath("a") && QDir(dir.path()).mkpath("b"));
    const QString clipA = dir.filePath("a/walk.bvh"), clipB = dir.filePath("b/walk.bvh");
    const QString root = perUser.filePath("edits");
    // Tests run as root, for whom every folder is writable: the probe says which are not.
    FolderHome backend = folderHome(root, [&](const std::string& f) {
        const QString folder = QString::fromStdString(f);
        return !folder.endsWith("/a") && !folder.endsWith("/b");
    });
    const ClipRef a { clipA.toStdString() }, b { clipB.toStdString() };
    const auto location = [&](const ClipRef& r) {
        return QString::fromStdString(backend.location(r, AnnotationKind::Edits));
    };
    QVERIFY(backend.isFallback(a, AnnotationKind::Edits));
    QVERIFY(location(a).startsWith(root + "/"));
    QVERIFY(location(a) != location(b)); // keyed by the absolute path
    // The one per-user scheme: the clip's name and 16 hex digits of XXH3-64 of its absolute
    // path (independently: the name and the digit count, and that it is not the SHA-1 name).
    QVERIFY(QFileInfo(location(a)).fileName().startsWith("walk.bvh-"));
    QCOMPARE(QFileInfo(location(a)).fileName().size(),
        QStringLiteral("walk.bvh-0123456789abcdef.keypose.json").size());
    QVERIFY(location(a) != legacyAnnotationPath(clipA, AnnotationKind::Edits, root));

    // A sidecar shipped beside the read-only clip is read until the first save.
    KeyposeEdits shipped;
    shipped.overrides = { { 7, true } };
    saveEdits(sidecarPath(clipA.toStdString()), "walk.bvh", shipped);
    QCOMPARE(backend.edits(a), shipped);

    KeyposeEdits mine;
    mine.overrides = { { 7, true }, { 90, false } };
    backend.changeEdits(a, editChanges(shipped, mine));
    QCOMPARE(loadEdits(location(a).toStdString()), mine);
    QCOMPARE(loadEdits(sidecarPath(clipA.toStdString())), shipped); // the clip's folder untouched
    QCOMPARE(backend.edits(a), mine);
    QVERIFY(backend.edits(b).empty());
}

// The same without a probe, on a folder that really is read-only: run as an unprivileged user
// (root writes anywhere). ctest runs it so, under setpriv, as keypose_ui_annotation_store_unprivileged.
void TestAnnotationStore::realReadOnlyFolder()
{
    if (geteuid() == 0)
        QSKIP("root ignores permissions; keypose_ui_annotation_store_unprivileged runs this as "
              "nobody");
    QTemporaryDir dir, perUser;
    const QString clip = dir.filePath("07_01.bvh");
    QVERIFY(QFile::copy(m_source, clip));
    QVERIFY(QFile::setPermissions(
        dir.path(), QFile::ReadOwner | QFile::ExeOwner | QFile::ReadOther | QFile::ExeOther));
    FolderHomeOptions options;
    options.perUserRoot = perUser.filePath("edits").toStdString();
    FolderHome backend(options);
    KeyposeDocument doc;
    AnnotationStore store(&doc);
    store.setHome(makeFolderHome(perUser.filePath("edits")));
    QVERIFY(store.open(ClipRef { clip.toStdString() }, nullptr).empty());
    doc.reset(m_clip, m_analysis, {});
    QVERIFY(store.isFallback(AnnotationKind::Edits));
    QSignalSpy saved(&store, &AnnotationStore::saved);
    QSignalSpy failed(&store, &AnnotationStore::saveFailed);
    const int frame = m_analysis->keyposes.front();
    doc.undoStack()->push(new SetKeyposeCommand(&doc, frame, false));
    QVERIFY(saved.wait(2000));
    QVERIFY(failed.isEmpty());
    QVERIFY(!QFileInfo::exists(QString::fromStdString(sidecarPath(clip.toStdString()))));
    QCOMPARE(loadEdits(backend.perUserPath(clip.toStdString(), AnnotationKind::Edits)).overrides,
        (std::map<int, bool> { { frame, false } }));
    QFile::setPermissions(dir.path(), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
}

void TestAnnotationStore::savesAfterPushNotInsideIt()
{
    KeyposeDocument doc;
    auto home = std::make_shared<MemoryHome>();
    MemoryHome* backend = home.get();
    AnnotationStore store(&doc);
    store.setHome(home);
    QVERIFY(store.open(ClipRef { "clip.bvh" }, nullptr).empty());
    doc.reset(m_clip, m_analysis, {});
    QSignalSpy saved(&store, &AnnotationStore::saved);
    int writesInPush = -1;
    QObject::connect(
        &doc, &KeyposeDocument::editsChanged, &store, [&] { writesInPush = backend->writes; });
    const int frame = m_analysis->keyposes.front();
    doc.undoStack()->push(new SetKeyposeCommand(&doc, frame, false));
    QCOMPARE(writesInPush, 0); // nothing written inside redo()
    QCOMPARE(backend->writes, 0); // nor before push() returned
    QVERIFY(store.hasUnsaved(AnnotationKind::Edits));
    QVERIFY(saved.wait(2000));
    QCOMPARE(backend->writes, 1);
    QCOMPARE(
        backend->stored.value("clip.bvh").overrides, (std::map<int, bool> { { frame, false } }));
    QCOMPARE(doc.undoStack()->cleanIndex(), doc.undoStack()->index()); // clean is now
    QVERIFY(!store.hasUnsaved(AnnotationKind::Edits));
    doc.undoStack()->undo();
    QVERIFY(saved.wait(2000));
    QVERIFY(backend->stored.value("clip.bvh").empty());
    QCOMPARE(doc.undoStack()->cleanIndex(), 0);
}

void TestAnnotationStore::failedSaveKeepsTheEditAndRetries()
{
    MemoryFixture f(m_clip, m_analysis);
    KeyposeDocument& doc = f.doc;
    MemoryHome* backend = f.backend;
    AnnotationStore& store = f.store;
    QSignalSpy failed(&store, &AnnotationStore::saveFailed);
    QSignalSpy saved(&store, &AnnotationStore::saved);
    backend->failing = true;
    const int first = m_analysis->keyposes[0], second = m_analysis->keyposes[1];
    doc.undoStack()->push(new SetKeyposeCommand(&doc, first, false));
    QVERIFY(failed.wait(2000));
    QCOMPARE(failed.first().at(1).toString(), QStringLiteral("disk full"));
    QVERIFY(!doc.isKeypose(first)); // kept in memory
    QVERIFY(store.hasUnsaved(AnnotationKind::Edits));
    QCOMPARE(store.lastError(AnnotationKind::Edits), QStringLiteral("disk full"));
    QVERIFY(!store.flush(AnnotationKind::Edits)); // a close or an open would have to ask
    // The next edit retries, and once the disk takes it everything is stored.
    backend->failing = false;
    doc.undoStack()->push(new SetKeyposeCommand(&doc, second, false));
    QVERIFY(saved.wait(2000));
    QCOMPARE(backend->stored.value("clip.bvh").overrides,
        (std::map<int, bool> { { first, false }, { second, false } }));
    QVERIFY(store.lastError(AnnotationKind::Edits).isEmpty());
    QVERIFY(store.flush(AnnotationKind::Edits));
}

// Issue 14: what is written is the frames this store changed, never the whole set.
void TestAnnotationStore::savesOnlyTheChangedFrames()
{
    MemoryFixture f(m_clip, m_analysis);
    KeyposeDocument& doc = f.doc;
    MemoryHome* backend = f.backend;
    AnnotationStore& store = f.store;
    QSignalSpy saved(&store, &AnnotationStore::saved);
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
void TestAnnotationStore::outsideChangesMergedNotErased()
{
    MemoryFixture f(m_clip, m_analysis);
    KeyposeDocument& doc = f.doc;
    MemoryHome* backend = f.backend;
    AnnotationStore& store = f.store;
    QSignalSpy saved(&store, &AnnotationStore::saved);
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
    const std::set<int> changed = store.mergeOutside().frames;
    QCOMPARE(changed, (std::set<int> { theirs })); // `both` keeps this store's value
    QVERIFY(!doc.isKeypose(mine) && !doc.isKeypose(theirs) && doc.isKeypose(both));
    // `both` is stored already, with this store's value: nothing left to write.
    QVERIFY(!store.hasUnsaved(AnnotationKind::Edits));
    QVERIFY(store.flush(AnnotationKind::Edits));
    // Stored: this store's two frames and the other writer's one; `both` by the last writer.
    KeyposeEdits expected;
    setKeypose(expected, k, mine, false);
    setKeypose(expected, k, theirs, false);
    setKeypose(expected, k, both, true);
    QCOMPARE(backend->stored.value("clip.bvh"), expected);
    // Undo of this store's first edit brings `mine` back and leaves `theirs` alone.
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    QVERIFY(store.flush(AnnotationKind::Edits));
    QVERIFY(doc.isKeypose(mine) && !doc.isKeypose(theirs));
    QCOMPARE(
        backend->stored.value("clip.bvh").overrides, (std::map<int, bool> { { theirs, false } }));
    QVERIFY(store.mergeOutside().frames.empty()); // nothing new outside
}

// The sidecar backend reads the file as it is now before writing its changes.
void TestAnnotationStore::sidecarKeepsAnotherWritersFrames()
{
    QTemporaryDir dir, perUser;
    const QString clip = dir.filePath("07_01.bvh");
    FolderHome backend = folderHome(perUser.path(), always);
    const ClipRef ref { clip.toStdString() };
    backend.changeEdits(ref, { { 12, true } });
    // Another writer (a second window) adds 30 to the file.
    KeyposeEdits other = loadEdits(sidecarPath(clip.toStdString()));
    other.overrides[30] = false;
    saveEdits(sidecarPath(clip.toStdString()), "07_01.bvh", other);
    backend.changeEdits(ref, { { 40, true }, { 12, std::nullopt } });
    QCOMPARE(loadEdits(sidecarPath(clip.toStdString())).overrides,
        (std::map<int, bool> { { 30, false }, { 40, true } }));
}

// Issue 15: a read-only folder's annotations that an older Keypose kept under Qt's
// AppDataLocation, named by SHA-1 of the clip's absolute path, are read (never lost), and the
// first save writes the new per-user place with them merged in; the old files stay as they were.
void TestAnnotationStore::sha1FilesOfAnOlderKeyposeAreMigrated()
{
    QTemporaryDir dir, perUser, legacy;
    QVERIFY(QDir(dir.path()).mkpath("ro"));
    const QString clip = dir.filePath("ro/walk.bvh");
    const auto readOnly
        = [](const std::string& f) { return !QString::fromStdString(f).endsWith("/ro"); };
    // The old scheme restated by hand: <root>/edits|truth/<name>-<16 hex of SHA-1>.<suffix>.
    const QByteArray sha1 = QCryptographicHash::hash(
        QFileInfo(clip).absoluteFilePath().toUtf8(), QCryptographicHash::Sha1)
                                .toHex()
                                .left(16);
    const QString oldEdits = legacy.filePath("edits/walk.bvh-" + sha1 + ".keypose.json");
    const QString oldTruth = legacy.filePath("truth/walk.bvh-" + sha1 + ".truth.json");
    QVERIFY(QDir(legacy.path()).mkpath("edits") && QDir(legacy.path()).mkpath("truth"));
    KeyposeEdits old;
    old.overrides = { { 5, true }, { 60, false } };
    saveEdits(oldEdits.toStdString(), "walk.bvh", old);
    GroundTruth oldMarks;
    oldMarks.clip = "walk.bvh";
    oldMarks.category = "walk";
    oldMarks.madeBy = "a person";
    oldMarks.frames = { 10, 40 };
    saveTruth(oldTruth.toStdString(), oldMarks);

    FolderHome home = folderHome(perUser.path(), readOnly, legacy.path());
    const ClipRef ref { clip.toStdString() };
    QCOMPARE(home.edits(ref), old);
    QVERIFY(home.truth(ref));
    QCOMPARE(home.truth(ref)->frames, oldMarks.frames);
    const QString newEdits = QString::fromStdString(home.location(ref, AnnotationKind::Edits));
    QVERIFY(newEdits.startsWith(perUser.path() + "/"));
    QVERIFY(!QFileInfo::exists(newEdits));

    home.changeEdits(ref, { { 90, false } });
    KeyposeEdits expected = old;
    expected.overrides[90] = false;
    QCOMPARE(loadEdits(newEdits.toStdString()), expected); // old + the change, at the new place
    QCOMPARE(loadEdits(oldEdits.toStdString()), old); // the old file as it was
    QCOMPARE(home.edits(ref), expected);

    GroundTruth more = oldMarks;
    more.frames.push_back(70);
    home.changeTruth(ref, oldMarks, more);
    const QString newTruth = QString::fromStdString(home.location(ref, AnnotationKind::Truth));
    QCOMPARE(loadTruth(newTruth.toStdString()).frames, (std::vector<int> { 10, 40, 70 }));
    QCOMPARE(loadTruth(oldTruth.toStdString()).frames, oldMarks.frames);
    // No one writes beside the read-only clip.
    QVERIFY(!QFileInfo::exists(QString::fromStdString(sidecarPath(clip.toStdString()))));
    QVERIFY(!QFileInfo::exists(QString::fromStdString(truthPathFor(clip.toStdString()))));
}

// Edits and ground truth are two kinds over one store: one undo stack, one queued write each,
// a failure of one kind keeps that kind unsaved and says which.
void TestAnnotationStore::oneStoreWritesBothKinds()
{
    MemoryFixture f(m_clip, m_analysis);
    KeyposeDocument& doc = f.doc;
    MemoryHome* home = f.backend;
    AnnotationStore& store = f.store;
    QSignalSpy saved(&store, &AnnotationStore::saved);
    const std::vector<int>& k = m_analysis->keyposes;
    GroundTruth fresh;
    fresh.clip = "clip.bvh";
    fresh.category = "walk";
    fresh.madeBy = "a person";
    doc.undoStack()->push(new SetKeyposeCommand(&doc, k[0], false));
    doc.undoStack()->push(new SetTruthFrameCommand(&doc, k[0], true, fresh));
    doc.undoStack()->push(new SetTruthFrameCommand(&doc, k[1], true, fresh));
    QVERIFY(QTest::qWaitFor(
        [&] {
            return !store.hasUnsaved(AnnotationKind::Edits)
                && !store.hasUnsaved(AnnotationKind::Truth);
        },
        5000));
    QCOMPARE(home->stored.value("clip.bvh").overrides, (std::map<int, bool> { { k[0], false } }));
    QVERIFY(home->storedTruth);
    QCOMPARE(home->storedTruth->frames, (std::vector<int> { k[0], k[1] }));
    bool editsSaved = false, truthSaved = false;
    for (const QList<QVariant>& args : saved) {
        const auto kind = args.at(0).value<AnnotationKind>();
        editsSaved |= kind == AnnotationKind::Edits;
        truthSaved |= kind == AnnotationKind::Truth;
    }
    QVERIFY(editsSaved && truthSaved);
    // One mark cannot be scored: the truth is not written, the edits are, and the error says so.
    QSignalSpy failed(&store, &AnnotationStore::saveFailed);
    const int truthWrites = home->truthWrites;
    doc.undoStack()->push(new SetTruthFrameCommand(&doc, k[1], false, fresh));
    QVERIFY(failed.wait(2000));
    QCOMPARE(failed.first().at(0).value<AnnotationKind>(), AnnotationKind::Truth);
    QCOMPARE(home->truthWrites, truthWrites);
    QVERIFY(store.hasUnsaved(AnnotationKind::Truth));
    QVERIFY(!store.hasUnsaved(AnnotationKind::Edits));
    QVERIFY(store.lastError(AnnotationKind::Truth).contains("two or more marks"));
}

QTEST_MAIN(TestAnnotationStore)
#include "test_annotation_store.moc"
