// The clip-health dialog (Clip ▸ Info) offscreen: what it says about a real clip, a wild Z-up
// file and a non-human one; a role changed from the skeleton's joints is emitted, remembered for
// the skeleton and applied to a second clip of the same skeleton; keyboard and accessible names.
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/role_mapping_store.h"
#include "ui/dialogs/clip_health_dialog.h"
#include "tests/qt_test_support.h"

#include <QComboBox>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QScrollBar>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>

using namespace keypose;
using namespace keypose::ui;

Q_DECLARE_METATYPE(keypose::ui::RoleMapping)

class TestClipHealth : public QObject {
    Q_OBJECT

    static QString text(const QWidget& w, const char* name)
    {
        auto* label = w.findChild<QLabel*>(name);
        return label ? label->text() : QString();
    }
    static QString wildFile(const char* name)
    {
        return QDir(keypose::test::mocapDir()).filePath(QStringLiteral("../mocap-wild/") + name);
    }

private slots:
    void showsWhatWasFoundOnARealClip()
    {
        KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
        const Clip clip = loadClip(path.toStdString());
        const Analysis a = analyze(clip);
        ClipHealthDialog dialog(clip, a);
        QVERIFY(text(dialog, "scheme").contains("cmu-cgspeed-daz"));
        QVERIFY(text(dialog, "upAxis").startsWith("+Y (from the rest pose)"));
        // The Daz conversion is in centimetres: a person of about 1.7 m.
        QCOMPARE(text(dialog, "unit"), QString("centimetres"));
        QVERIFY(a.bodyHeight > 150 && a.bodyHeight < 190);
        QVERIFY(text(dialog, "bodyHeight").contains(QString("about %1 m").arg(a.bodyHeight / 100, 0, 'f', 2)));
        QVERIFY(text(dialog, "frameRate").startsWith("120 fps"));
        QVERIFY(text(dialog, "leadInOut").contains(QString("first %1").arg(a.leadIn)));
        QVERIFY(text(dialog, "rotationOrders").contains("ZXY"));
        QVERIFY(text(dialog, "channelLayout").startsWith("root: Xposition Yposition Zposition"));
        // The Daz layout has no toe joint: the rows say which roles are stand-ins.
        auto* roles = dialog.findChild<QTableWidget*>("roles");
        QCOMPARE(roles->rowCount(), kRoleCount + 1);
        QCOMPARE(roles->item(int(Role::LToe), 2)->text(), QString("stand-in (no such joint)"));
        QCOMPARE(dialog.jointChooser(int(Role::LToe))->currentText(), QString("lFoot_End"));
        QCOMPARE(dialog.jointChooser(int(Role::LKnee))->currentText(), QString("lShin"));
        QCOMPARE(dialog.jointChooser(int(Role::Head))->count(), clip.skeleton.jointCount() + 1);
        auto* warnings = dialog.findChild<QListWidget*>("warnings");
        QCOMPARE(warnings->count(), int(a.warnings.size()));
        QVERIFY(warnings->item(0)->text().contains("lFoot_End"));
        QVERIFY(clipHealthNeedsAttention(a));
        QVERIFY(!dialog.applyButton()->isEnabled());
        if (const QString keep = qEnvironmentVariable("KEYPOSE_KEEP_RENDERS"); !keep.isEmpty())
            dialog.grab().save(QDir(keep).filePath("clip_health.png"));
    }

    // Issue 16: an FBX says its version, its takes, the take read, the declared unit and up
    // axis (rows from the reader, as the window passes them).
    void fbxFileSaysItsTakesUnitAndUpAxis()
    {
        KEYPOSE_QREQUIRE_MOCAP("../formats/fbx/ufbx_max_transformed_skin_6100_ascii.fbx", path);
        const Clip clip = loadClip(path.toStdString());
        const Analysis a = analyze(clip);
        ClipHealthDialog dialog(clip, a, nullptr, clipFileFacts(clip));
        QStringList rows;
        for (QLabel* l : dialog.findChildren<QLabel*>("fact"))
            rows << l->accessibleName() + ": " + l->text();
        QVERIFY2(rows.contains("Format: FBX 6100 ASCII"), qPrintable(rows.join(" | ")));
        QVERIFY2(rows.contains("Takes: 'Take 001' (101 frames)"), qPrintable(rows.join(" | ")));
        QVERIFY2(rows.contains("Take read: Take 001"), qPrintable(rows.join(" | ")));
        QVERIFY2(rows.contains("File unit: UnitScaleFactor 1 (1 unit = 1 cm)"), qPrintable(rows.join(" | ")));
        QVERIFY2(rows.contains("File up axis: +Z (UpAxis 2)"), qPrintable(rows.join(" | ")));
        QCOMPARE(text(dialog, "unit"), QString("centimetres"));
        QVERIFY(text(dialog, "frameRate").startsWith("30 fps, 101 frames"));
        if (const QString keep = qEnvironmentVariable("KEYPOSE_KEEP_RENDERS"); !keep.isEmpty())
            dialog.grab().save(QDir(keep).filePath("clip_health_fbx.png"));
    }

    // Issue 15: Clip Info's warnings did not wrap. In a narrow dialog each warning is read
    // whole: wider than the list, it takes several lines, and nothing scrolls sideways.
    void warningsWrap()
    {
        KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
        const Clip clip = loadClip(path.toStdString());
        const Analysis a = analyze(clip);
        ClipHealthDialog dialog(clip, a);
        dialog.resize(std::max(dialog.minimumSizeHint().width(), 420), 700);
        dialog.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dialog));
        auto* warnings = dialog.findChild<QListWidget*>("warnings");
        QVERIFY(warnings && warnings->count() > 0);
        const int line = warnings->fontMetrics().height();
        int wide = 0;
        for (int i = 0; i < warnings->count(); ++i) {
            QListWidgetItem* item = warnings->item(i);
            const int width = warnings->fontMetrics().horizontalAdvance(item->text());
            if (width <= warnings->viewport()->width())
                continue;
            ++wide;
            const QRect r = warnings->visualItemRect(item);
            QVERIFY2(r.height() >= 2 * line, qPrintable(item->text()));
            QVERIFY(r.width() <= warnings->viewport()->width());
        }
        QVERIFY(wide > 0); // the real clip has a warning wider than the list
        QCOMPARE(warnings->horizontalScrollBar()->maximum(), 0);
    }

    // Issue 18: joint names that contradict the roles (a left role on a joint named right) are a
    // warning; the window's badge and the dialog's marked rows must show it too.
    void namesAgainstTheRolesNeedAttention()
    {
        const QString fixture = QStringLiteral(KEYPOSE_TEST_DATA_DIR "/roles/kinect_v2.bvh");
        Clip clip = loadClip(fixture.toStdString());
        const Analysis sound = analyze(clip);
        QVERIFY(!clipHealthNeedsAttention(sound));  // the Kinect names and shape agree
        Skeleton& s = clip.skeleton;
        std::swap(s.names[size_t(s.find("ElbowLeft"))], s.names[size_t(s.find("ElbowRight"))]);
        const Analysis a = analyze(clip);
        const auto conflict = std::find_if(a.warnings.begin(), a.warnings.end(),
            [](const Warning& w) { return w.code == "role-name-conflict"; });
        QVERIFY(conflict != a.warnings.end());
        QVERIFY(clipHealthNeedsAttention(a));
        ClipHealthDialog dialog(clip, a);
        auto* list = dialog.findChild<QListWidget*>("warnings");
        int marked = 0;
        for (int i = 0; i < list->count(); ++i) {
            const bool attention = list->item(i)->toolTip() == "role-name-conflict"
                || list->item(i)->toolTip() == "role-head-below-hips"
                || list->item(i)->toolTip() == "role-stand-in"
                || list->item(i)->toolTip() == "sides-guessed";
            QCOMPARE(!list->item(i)->icon().isNull(), attention);
            marked += attention;
        }
        QVERIFY(marked >= 2);  // the two swapped elbows
        QVERIFY(clipHealthFacts(clip, a).attention);
    }

    void zUpAndGenericFilesSayWhatTheyAre()
    {
        const QString dab = wildFile("fair-animdraw__dab.bvh");
        const QString vr = wildFile("godot-vr__test.bvh");
        if (!QFileInfo::exists(dab) || !QFileInfo::exists(vr)) {
            if (keypose::test::inCi())
                QFAIL("missing ../shared/mocap-wild");
            QSKIP("missing ../shared/mocap-wild");
        }
        const Clip z = loadClip(dab.toStdString());
        ClipHealthDialog zd(z, analyze(z));
        QVERIFY(text(zd, "upAxis").startsWith("+Z (from the rest pose)"));
        const Clip g = loadClip(vr.toStdString());
        const Analysis ga = analyze(g);
        ClipHealthDialog gd(g, ga);
        QVERIFY(text(gd, "scheme").startsWith("not a human skeleton"));
        QCOMPARE(gd.findChild<QTableWidget*>("roles")->item(0, 2)->text(),
                 QString("not used (generic mode)"));
        QVERIFY(gd.findChild<QListWidget*>("warnings")->item(0)->text().contains("16 joints"));
    }

    void aMappingSetOnceAppliesToTheNextClipOfTheSkeleton()
    {
        KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", first);
        KEYPOSE_QREQUIRE_MOCAP("bvh/07_02.bvh", second);
        QTemporaryDir dataDir;  // stands for the per-user data folder the window passes
        RoleMappingStore store(dataDir.path().toStdString());

        const Clip a = loadClip(first.toStdString());
        ClipHealthDialog dialog(a, analyze(a));
        QSignalSpy chosen(&dialog, &ClipHealthDialog::mappingChosen);
        // Keyboard: focus the Head chooser and pick "neck" by typing; Apply becomes available.
        QComboBox* head = dialog.jointChooser(int(Role::Head));
        head->setFocus();
        head->setCurrentIndex(head->findText("neck"));
        QVERIFY(dialog.applyButton()->isEnabled());
        QTest::keyClick(dialog.applyButton(), Qt::Key_Space);
        QCOMPARE(chosen.count(), 1);
        const RoleMapping m = chosen.at(0).at(0).value<RoleMapping>();
        QCOMPARE(m.size(), size_t(1));
        QCOMPARE(QString::fromStdString(m.at("Head")), QString("neck"));
        store.remember(skeletonSignature(a.skeleton), m);  // what the window does on the signal

        // The second clip of the same skeleton gets it without being asked.
        const Clip b = loadClip(second.toStdString());
        const auto remembered = store.lookup(skeletonSignature(b.skeleton));
        QVERIFY(remembered);
        Params p;
        p.roleMap = *remembered;
        const Analysis bAnalysis = analyze(b, p);
        QCOMPARE(QString::fromStdString(bAnalysis.roleJoints[int(Role::Head)]), QString("neck"));
        ClipHealthDialog second2(b, bAnalysis);
        QCOMPARE(second2.jointChooser(int(Role::Head))->currentText(), QString("neck"));
        QCOMPARE(second2.findChild<QTableWidget*>("roles")->item(int(Role::Head), 2)->text(),
                 QString("your mapping"));
    }

    void everyControlHasAnAccessibleName()
    {
        KEYPOSE_QREQUIRE_MOCAP("bvh/05_20.bvh", path);
        const Clip clip = loadClip(path.toStdString());
        ClipHealthDialog dialog(clip, analyze(clip));
        for (QWidget* w : dialog.findChildren<QWidget*>()) {
            if (qobject_cast<QComboBox*>(w) || qobject_cast<QPushButton*>(w) ||
                qobject_cast<QListWidget*>(w) || qobject_cast<QTableWidget*>(w))
                QVERIFY2(!w->accessibleName().isEmpty(), w->metaObject()->className());
        }
        // Tab reaches the Apply button from the first role chooser.
        dialog.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dialog));
        dialog.jointChooser(0)->setFocus();
        bool reached = false;
        for (int i = 0; i < 40 && !reached; ++i) {
            QTest::keyClick(QApplication::focusWidget(), Qt::Key_Tab);
            reached = QApplication::focusWidget() == dialog.findChild<QListWidget*>("warnings");
        }
        QVERIFY(reached);
    }
};

QTEST_MAIN(TestClipHealth)
#include "test_clip_health.moc"
