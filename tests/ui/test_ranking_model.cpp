// The ranking model, the document and the undo commands, on a hand-built Analysis (no GL, no
// files): QAbstractItemModelTester checks the model's consistency through every edit.
#include "core/keypose/edits.h"
#include "ui/commands/keypose_commands.h"
#include "ui/models/keypose_document.h"
#include "ui/models/keypose_list_export.h"
#include "ui/models/ranking_model.h"

#include <QAbstractItemModelTester>
#include <QSignalSpy>
#include <QtTest>

using namespace keypose;
using namespace keypose::ui;

namespace {

// Five candidates at frames 20, 60, 120, 180, 250; the automatic keyposes are 60, 120, 180.
std::shared_ptr<Analysis> makeAnalysis()
{
    auto a = std::make_shared<Analysis>();
    a->clip = "hand.bvh";
    a->fps = 120.0;
    a->frames = 300;
    a->firstFrame = 0;
    a->lastFrame = 299;
    a->speed = Eigen::VectorXd::LinSpaced(299, 1.0, 2.0);
    const int frames[] = {20, 60, 120, 180, 250};
    const double intensity[] = {3.0, 18.0, 16.0, 17.0, 5.0};
    const int rank[] = {5, 1, 3, 2, 4};
    for (int i = 0; i < 5; ++i) {
        Candidate c;
        c.frame = frames[i];
        c.intensity = intensity[i];
        c.rank = rank[i];
        c.cluster = (i == 0 || i == 4) ? 0 : 1;
        c.keypose = c.cluster == 1;
        c.chain = {{1, 8.0, frames[i], 0.5}, {2, 7.6, frames[i] + 1, 0.4}};
        a->candidates.push_back(c);
    }
    a->keyposes = {60, 120, 180};
    return a;
}

int keyposeRow(const RankingModel& model, int frame)
{
    const int row = model.rowOfFrame(frame);
    return row;
}

bool checked(const RankingModel& model, int row)
{
    return model.index(row, RankingModel::KeyposeColumn).data(Qt::CheckStateRole).toInt() ==
           Qt::Checked;
}

}  // namespace

class TestRankingModel : public QObject {
    Q_OBJECT
private slots:
    void rowsAreInRankOrder();
    void checkboxTogglesThroughUndoStack();
    void manualKeyposeAddsAndRemovesARow();
    void resetIsUndoable();
    void reanalysisKeepsEdits();
    void exportListsEditedKeyposes();
};

void TestRankingModel::rowsAreInRankOrder()
{
    KeyposeDocument doc;
    RankingModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    doc.reset(makeAnalysis());
    QCOMPARE(model.rowCount(), 5);
    QCOMPARE(model.columnCount(), int(RankingModel::ColumnCount));
    const int expected[] = {60, 180, 120, 250, 20};
    for (int row = 0; row < 5; ++row) {
        QCOMPARE(model.frameAt(row), expected[row]);
        QCOMPARE(model.index(row, RankingModel::RankColumn).data().toInt(), row + 1);
        QCOMPARE(checked(model, row), row < 3);
    }
    QCOMPARE(model.index(0, RankingModel::TimeColumn).data().toString(), QStringLiteral("0.50"));
    QCOMPARE(model.index(0, RankingModel::IntensityColumn).data().toString(),
             QStringLiteral("18.00"));
    QVERIFY(model.flags(model.index(0, RankingModel::KeyposeColumn)) & Qt::ItemIsUserCheckable);
    QVERIFY(!(model.flags(model.index(0, RankingModel::FrameColumn)) & Qt::ItemIsUserCheckable));
}

void TestRankingModel::checkboxTogglesThroughUndoStack()
{
    KeyposeDocument doc;
    RankingModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    doc.reset(makeAnalysis());
    QSignalSpy changed(&model, &QAbstractItemModel::dataChanged);

    // Uncheck the strongest keypose (frame 60).
    const QModelIndex cell = model.index(keyposeRow(model, 60), RankingModel::KeyposeColumn);
    QVERIFY(model.setData(cell, Qt::Unchecked, Qt::CheckStateRole));
    QCOMPARE(doc.keyposes(), (std::vector<int>{120, 180}));
    QCOMPARE(doc.undoStack()->count(), 1);
    QVERIFY(!checked(model, cell.row()));
    QVERIFY(changed.count() >= 1);
    QCOMPARE(model.index(cell.row(), RankingModel::KeyposeColumn).data().toString(),
             QStringLiteral("removed"));

    // Check a candidate that is not an automatic keypose (frame 250).
    const QModelIndex other = model.index(keyposeRow(model, 250), RankingModel::KeyposeColumn);
    QVERIFY(model.setData(other, Qt::Checked, Qt::CheckStateRole));
    QCOMPARE(doc.keyposes(), (std::vector<int>{120, 180, 250}));
    QCOMPARE(doc.edits().overrides, (std::map<int, bool>{{60, false}, {250, true}}));
    QCOMPARE(model.rowCount(), 5);  // candidate rows never appear or vanish

    doc.undoStack()->undo();
    QCOMPARE(doc.keyposes(), (std::vector<int>{120, 180}));
    doc.undoStack()->undo();
    QCOMPARE(doc.keyposes(), (std::vector<int>{60, 120, 180}));
    QVERIFY(doc.edits().empty());
    QVERIFY(checked(model, cell.row()));
    doc.undoStack()->redo();
    QCOMPARE(doc.keyposes(), (std::vector<int>{120, 180}));
    QVERIFY(doc.undoStack()->undoText().contains(QStringLiteral("60")));

    // Setting the state it already has pushes nothing.
    const int before = doc.undoStack()->count();
    QVERIFY(model.setData(model.index(keyposeRow(model, 120), RankingModel::KeyposeColumn),
                          Qt::Checked, Qt::CheckStateRole));
    QCOMPARE(doc.undoStack()->count(), before);
    QVERIFY(!model.setData(model.index(0, RankingModel::FrameColumn), 5, Qt::EditRole));
}

void TestRankingModel::manualKeyposeAddsAndRemovesARow()
{
    KeyposeDocument doc;
    RankingModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    doc.reset(makeAnalysis());
    QSignalSpy inserted(&model, &QAbstractItemModel::rowsInserted);
    QSignalSpy removed(&model, &QAbstractItemModel::rowsRemoved);

    doc.undoStack()->push(new SetKeyposeCommand(&doc, 100, true));
    doc.undoStack()->push(new SetKeyposeCommand(&doc, 90, true));
    QCOMPARE(inserted.count(), 2);
    QCOMPARE(model.rowCount(), 7);
    // Manual rows come after the candidates, in time order.
    QCOMPARE(model.frameAt(5), 90);
    QCOMPARE(model.frameAt(6), 100);
    QVERIFY(model.index(5, 0).data(RankingModel::ManualRole).toBool());
    QCOMPARE(model.index(5, 0).data(RankingModel::CandidateRole).toInt(), -1);
    QCOMPARE(model.index(6, RankingModel::RankColumn).data().toString(), QStringLiteral("manual"));
    QVERIFY(checked(model, 6));
    QCOMPARE(doc.keyposes(), (std::vector<int>{60, 90, 100, 120, 180}));
    QCOMPARE(doc.manualKeyposes(), (std::vector<int>{90, 100}));

    // Unchecking a manual keypose removes its row.
    QVERIFY(model.setData(model.index(6, RankingModel::KeyposeColumn), Qt::Unchecked,
                          Qt::CheckStateRole));
    QCOMPARE(removed.count(), 1);
    QCOMPARE(model.rowCount(), 6);
    QCOMPARE(doc.keyposes(), (std::vector<int>{60, 90, 120, 180}));
    doc.undoStack()->undo();  // back comes frame 100
    QCOMPARE(model.rowCount(), 7);
    QCOMPARE(model.frameAt(6), 100);
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    QCOMPARE(model.rowCount(), 5);
    QVERIFY(doc.edits().empty());
}

void TestRankingModel::resetIsUndoable()
{
    KeyposeDocument doc;
    RankingModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    doc.reset(makeAnalysis());
    doc.undoStack()->push(new SetKeyposeCommand(&doc, 120, false));
    doc.undoStack()->push(new SetKeyposeCommand(&doc, 33, true));
    const KeyposeEdits edited = doc.edits();
    QCOMPARE(edited.overrides.size(), size_t(2));
    doc.undoStack()->push(new ResetEditsCommand(&doc));
    QVERIFY(doc.edits().empty());
    QCOMPARE(doc.keyposes(), (std::vector<int>{60, 120, 180}));
    QCOMPARE(model.rowCount(), 5);
    doc.undoStack()->undo();
    QCOMPARE(doc.edits(), edited);
    QCOMPARE(model.rowCount(), 6);
    QCOMPARE(doc.keyposes(), (std::vector<int>{33, 60, 180}));
}

void TestRankingModel::reanalysisKeepsEdits()
{
    KeyposeDocument doc;
    RankingModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    doc.reset(makeAnalysis());
    doc.undoStack()->push(new SetKeyposeCommand(&doc, 60, false));
    // New parameters: frame 250 is now automatic too.
    auto again = makeAnalysis();
    again->candidates[4].keypose = true;
    again->keyposes = {60, 120, 180, 250};
    doc.setAnalysis(again);
    QCOMPARE(doc.keyposes(), (std::vector<int>{120, 180, 250}));
    QCOMPARE(doc.undoStack()->count(), 1);
    doc.undoStack()->undo();
    QCOMPARE(doc.keyposes(), (std::vector<int>{60, 120, 180, 250}));
    // A new clip clears the history.
    doc.reset(makeAnalysis());
    QCOMPARE(doc.undoStack()->count(), 0);
}

void TestRankingModel::exportListsEditedKeyposes()
{
    KeyposeDocument doc;
    doc.reset(makeAnalysis());
    doc.undoStack()->push(new SetKeyposeCommand(&doc, 120, false));
    doc.undoStack()->push(new SetKeyposeCommand(&doc, 250, true));
    doc.undoStack()->push(new SetKeyposeCommand(&doc, 99, true));
    const QStringList lines = keyposeListCsv(doc).trimmed().split('\n');
    QCOMPARE(lines.size(), 5);
    QCOMPARE(lines[0], QStringLiteral("frame,time,intensity,rank,origin"));
    QCOMPARE(lines[1], QStringLiteral("60,0.5000,18.0000,1,auto"));
    QCOMPARE(lines[2], QStringLiteral("99,0.8250,,,manual"));
    QCOMPARE(lines[3], QStringLiteral("180,1.5000,17.0000,2,auto"));
    QCOMPARE(lines[4], QStringLiteral("250,2.0833,5.0000,4,manual"));
    const QJsonDocument json = QJsonDocument::fromJson(keyposeListJson(doc).toUtf8());
    QVERIFY(json.isObject());
    const QJsonArray list = json.object().value("keyposes").toArray();
    QCOMPARE(list.size(), 4);
    QCOMPARE(list[1].toObject().value("frame").toInt(), 99);
    QVERIFY(list[1].toObject().value("rank").isNull());
    QCOMPARE(json.object().value("clip").toString(), QStringLiteral("hand.bvh"));
}

QTEST_GUILESS_MAIN(TestRankingModel)
#include "test_ranking_model.moc"
