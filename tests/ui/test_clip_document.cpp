// Two clip documents in one process (issue 15, "the document apart from the view"): each on its
// own real clip (bvh/07_01 and bvh/02_01, copied into a temporary folder), each drawn by its own
// ClipView. Each shows its own clip's analysis (checked against analyze() run here directly);
// an edit, a seek and an undo in one reach neither the other's document, nor its undo stack,
// nor its edits file; closing one (document first, then its view) leaves the other editing,
// undoing, playing and saving. Needs a GL context: run under Xvfb (label "gl").
#include "core/formats/clip_loader.h"
#include "core/keypose/edits.h"
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "ui/models/keypose_document.h"
#include "ui/models/ranking_model.h"
#include "ui/session/annotation_store.h"
#include "ui/session/clip_document.h"
#include "ui/session/clip_session.h"
#include "ui/session/clip_view.h"
#include "ui/session/playback_controller.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QApplication>
#include <QFile>
#include <QFileInfo>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>
#include <memory>

using namespace keypose;
using namespace keypose::ui;

namespace {

bool openAndWait(ClipDocument& doc, const QString& path)
{
    QSignalSpy ready(&doc, &ClipDocument::clipReady);
    QSignalSpy failed(&doc, &ClipDocument::loadFailed);
    doc.openClip(path);
    return QTest::qWaitFor([&] { return !ready.isEmpty() || !failed.isEmpty(); }, 60000)
        && !ready.isEmpty() && !doc.session()->isBusy();
}

// A frame of the clip that is not a keypose (and not the first analysed one).
int freeFrame(const KeyposeDocument& doc)
{
    const Analysis* a = doc.analysis();
    for (int f = a->firstFrame + 7; f < a->lastFrame; ++f)
        if (!doc.isKeypose(f))
            return f;
    return -1;
}

} // namespace

class TestClipDocument : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
    void init() { QSettings().clear(); }
    void twoDocumentsAreIndependent();
};

void TestClipDocument::twoDocumentsAreIndependent()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", sourceA);
    KEYPOSE_QREQUIRE_MOCAP("bvh/02_01.bvh", sourceB);
    QTemporaryDir dir;
    const QString pathA = dir.filePath(QStringLiteral("07_01.bvh"));
    const QString pathB = dir.filePath(QStringLiteral("02_01.bvh"));
    QVERIFY(QFile::copy(sourceA, pathA) && QFile::copy(sourceB, pathB));
    // The independent computation: each clip read and analysed here, without the GUI.
    const Analysis expectA = analyze(loadClip(pathA.toStdString()));
    const Analysis expectB = analyze(loadClip(pathB.toStdString()));
    QVERIFY(expectA.keyposes != expectB.keyposes);

    auto docA = std::make_unique<ClipDocument>();
    auto docB = std::make_unique<ClipDocument>();
    docA->setInteractive(false);
    docB->setInteractive(false);
    auto viewA = std::make_unique<ClipView>(docA.get());
    auto viewB = std::make_unique<ClipView>(docB.get());
    for (ClipView* v : { viewA.get(), viewB.get() }) {
        v->resize(1000, 700);
        v->show();
        QVERIFY(QTest::qWaitForWindowExposed(v));
    }
    QVERIFY(openAndWait(*docA, pathA));
    QVERIFY(openAndWait(*docB, pathB));

    // Each document holds its own clip and analysis; each view shows its own document's.
    KeyposeDocument* a = docA->document();
    KeyposeDocument* b = docB->document();
    QCOMPARE(QFileInfo(docA->session()->clipPath()).fileName(), QStringLiteral("07_01.bvh"));
    QCOMPARE(QFileInfo(docB->session()->clipPath()).fileName(), QStringLiteral("02_01.bvh"));
    QCOMPARE(a->keyposes(), expectA.keyposes);
    QCOMPARE(b->keyposes(), expectB.keyposes);
    QCOMPARE(viewA->rankingModel()->rowCount(), int(expectA.candidates.size()));
    QCOMPARE(viewB->rankingModel()->rowCount(), int(expectB.candidates.size()));
    QVERIFY(viewA->clipDocument() == docA.get() && viewB->clipDocument() == docB.get());

    // An edit in A: A's keyposes, undo stack and edits file change; B's do not.
    const int frameA = freeFrame(*a);
    QVERIFY(frameA >= 0);
    const int frameB = docB->playback()->frame();
    docA->playback()->seekFrame(frameA);
    QCOMPARE(docB->playback()->frame(), frameB);
    viewA->addKeyposeAtCurrentFrame();
    QVERIFY(a->isKeypose(frameA));
    QCOMPARE(a->undoStack()->count(), 1);
    QCOMPARE(b->undoStack()->count(), 0);
    QCOMPARE(b->keyposes(), expectB.keyposes);
    QVERIFY(b->edits().empty());
    QVERIFY(docA->annotations()->flush(AnnotationKind::Edits));
    QVERIFY(docB->annotations()->flush(AnnotationKind::Edits));
    const QString sidecarA = docA->annotations()->location(AnnotationKind::Edits);
    const QString sidecarB = docB->annotations()->location(AnnotationKind::Edits);
    QVERIFY(sidecarA != sidecarB);
    QVERIFY(QFileInfo::exists(sidecarA));
    QVERIFY2(!QFileInfo::exists(sidecarB), qPrintable(sidecarB));
    QCOMPARE(
        loadEdits(sidecarA.toStdString()).overrides, (std::map<int, bool> { { frameA, true } }));

    // Undo in B has nothing to undo and leaves A's edit alone.
    b->undoStack()->undo();
    QVERIFY(a->isKeypose(frameA));

    // Close A, its document first (the view lets go of the clip), then its view.
    docA.reset();
    QVERIFY(viewA->clipDocument() == nullptr);
    viewA.reset();

    // B still edits, undoes, plays and saves.
    const int frameB2 = freeFrame(*b);
    QVERIFY(frameB2 >= 0);
    docB->playback()->seekFrame(frameB2);
    QCOMPARE(docB->playback()->frame(), frameB2);
    viewB->toggleKeypose();
    QVERIFY(b->isKeypose(frameB2));
    QVERIFY(docB->annotations()->flush(AnnotationKind::Edits));
    QCOMPARE(
        loadEdits(sidecarB.toStdString()).overrides, (std::map<int, bool> { { frameB2, true } }));
    b->undoStack()->undo();
    QCOMPARE(b->keyposes(), expectB.keyposes);
    QSignalSpy frames(docB->playback(), &PlaybackController::frameChanged);
    docB->playback()->setPlaying(true);
    QVERIFY(QTest::qWaitFor([&] { return frames.count() >= 3; }, 10000));
    docB->playback()->setPlaying(false);
    // The edits file of A kept what A stored before it closed.
    QCOMPARE(
        loadEdits(sidecarA.toStdString()).overrides, (std::map<int, bool> { { frameA, true } }));
}

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("KeyposeTest"));
    QApplication::setApplicationName(QStringLiteral("keypose-clip-document-test"));
    TestClipDocument test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_clip_document.moc"
