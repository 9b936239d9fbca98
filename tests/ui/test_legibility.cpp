// Issue 15's last four defects, each measured as the user sees it: the clip window's plots at
// the window's default size (no two tick labels of the speed axis or of the scale-space colour
// scale overlap, each inside its pane), a near-static clip's speed axis (its tick labels and its
// title not clipped by the fixed left margin), the contact sheet of a clip with no keyposes (the
// title whole, "no keyposes" drawn), and the library's filter box (its width does not change
// as the counter grows). Label rectangles are computed here from the axis' own ticks, labels,
// fonts and paddings the way QCustomPlot 2.1 places them (QCPAxisPainterPrivate), not read
// back from the code under test. The near-static clip is derived at test time from a real one.
// Needs a GL context: run under Xvfb (label "gl").
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "tests/qt_test_support.h"
#include "ui/export/thumbnail_renderer.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/main_window.h"
#include "ui/session/clip_view.h"
#include "ui/views/scale_space_plot.h"
#include "ui/views/speed_plot.h"

#include <QApplication>
#include <QFile>
#include <QFontMetrics>
#include <QLabel>
#include <QLineEdit>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTextStream>
#include <QtTest>
#include <random>

using namespace keypose;
using namespace keypose::ui;

namespace {

bool openAndWait(MainWindow& w, const QString& path)
{
    QSignalSpy ready(&w, &MainWindow::clipReady);
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    w.openClip(path);
    const bool ok = QTest::qWaitFor([&] { return !ready.isEmpty() || !failed.isEmpty(); }, 60000)
        && !ready.isEmpty() && !w.clipDocument()->session()->isBusy();
    QTest::qWait(400); // queued replots, and the one after a layout changed an axis' length
    return ok;
}

// A near-static copy of the BVH `source` in `dir`: every frame is frame 0's channel values
// plus uniform noise of ±1e-9 (fixed seed), so its speed curve is float noise (~1e-9 bh/s).
QString nearStaticCopy(const QString& source, const QString& dir)
{
    QFile in(source);
    if (!in.open(QIODevice::ReadOnly | QIODevice::Text))
        return {};
    const QStringList lines = QString::fromUtf8(in.readAll()).split(QLatin1Char('\n'));
    int frameTime = -1;
    for (int i = 0; i < lines.size() && frameTime < 0; ++i)
        if (lines[i].trimmed().startsWith(QLatin1String("Frame Time")))
            frameTime = i;
    if (frameTime < 0 || frameTime + 1 >= lines.size())
        return {};
    QStringList first = lines[frameTime + 1].split(QLatin1Char(' '), Qt::SkipEmptyParts);
    int rows = 0;
    for (int i = frameTime + 1; i < lines.size(); ++i)
        rows += !lines[i].trimmed().isEmpty();
    const QString path = QDir(dir).filePath(QFileInfo(source).fileName());
    QFile out(path);
    if (!out.open(QIODevice::WriteOnly | QIODevice::Text))
        return {};
    QTextStream s(&out);
    for (int i = 0; i <= frameTime; ++i)
        s << lines[i] << '\n';
    std::mt19937 random(15);
    std::uniform_real_distribution<double> noise(-1e-9, 1e-9);
    for (int r = 0; r < rows; ++r) {
        QStringList row;
        for (const QString& v : first)
            row << QString::number(v.toDouble() + noise(random), 'f', 12);
        s << row.join(QLatin1Char(' ')) << '\n';
    }
    return path;
}

// A tick label's size as QCustomPlot draws it: "1.5e-08" with beautiful powers ('b' in the
// number format) is "1.5·10" and a raised exponent in a font 0.75 the size.
QSize tickLabelSize(const QCPAxis* axis, const QString& text)
{
    const QFont font = axis->tickLabelFont();
    const QString e = axis->parentPlot()->locale().exponential();
    const int at = text.indexOf(e);
    const bool beautiful
        = axis->numberFormat().contains(QLatin1Char('b')) && at > 0 && text.at(at - 1).isDigit();
    if (!beautiful)
        return QFontMetrics(font).boundingRect(0, 0, 0, 0, Qt::TextDontClip, text).size();
    QString base = text.left(at);
    const bool logOne = axis->scaleType() == QCPAxis::stLogarithmic && base == QLatin1String("1");
    base = logOne ? QStringLiteral("10")
                  : base + QChar(axis->numberFormat().contains(QLatin1Char('c')) ? 215 : 183)
            + QStringLiteral("10");
    QString exponent = text.mid(at + 1);
    while (exponent.size() > 2 && exponent.at(1) == QLatin1Char('0'))
        exponent.remove(1, 1);
    if (exponent.startsWith(QLatin1Char('+')))
        exponent.remove(0, 1);
    QFont small = font;
    if (small.pointSize() > 0)
        small.setPointSize(int(small.pointSize() * 0.75));
    else
        small.setPixelSize(int(small.pixelSize() * 0.75));
    const QRect b = QFontMetrics(font).boundingRect(0, 0, 0, 0, Qt::TextDontClip, base);
    const QRect x = QFontMetrics(small).boundingRect(0, 0, 0, 0, Qt::TextDontClip, exponent);
    return QSize(b.width() + x.width() + 2, b.height());
}

struct Label {
    QString text;
    QRect rect; // in the plot widget's pixels
};

// The tick labels of a vertical axis (left or right of its axis rect) where QCustomPlot puts
// them: beside the axis at tick length out + tick label padding, centred on the tick's pixel.
std::vector<Label> tickLabels(const QCPAxis* axis)
{
    std::vector<Label> out;
    const QRect rect = axis->axisRect()->rect();
    const QVector<double> ticks = axis->tickVector();
    const QVector<QString> texts = axis->tickVectorLabels();
    for (int i = 0; i < ticks.size() && i < texts.size(); ++i) {
        if (!axis->range().contains(ticks[i]))
            continue;
        const QSize size = tickLabelSize(axis, texts[i]);
        const int y = int(std::lround(axis->coordToPixel(ticks[i]))) - size.height() / 2;
        const int gap = axis->offset() + axis->tickLengthOut() + axis->tickLabelPadding();
        const int x = axis->axisType() == QCPAxis::atLeft ? rect.left() - gap - size.width()
                                                          : rect.right() + 1 + gap;
        out.push_back({ texts[i], QRect(QPoint(x, y), size) });
    }
    return out;
}

// The left axis' own label (rotated): its left edge, as QCPAxisPainterPrivate::draw places it.
int leftAxisLabelLeft(const QCPAxis* axis)
{
    int widest = 0;
    for (const Label& l : tickLabels(axis))
        widest = std::max(widest, l.rect.width());
    const int height = QFontMetrics(axis->labelFont())
                           .boundingRect(0, 0, 0, 0, Qt::TextDontClip, axis->label())
                           .height();
    return axis->axisRect()->rect().left() - axis->offset() - axis->tickLengthOut()
        - axis->tickLabelPadding() - widest - axis->labelPadding() - height;
}

// No two labels overlap or touch and each lies inside `widget`; `what` names the axis in a failure.
bool labelsLegible(
    const std::vector<Label>& labels, const QWidget* widget, const QString& what, QString& why)
{
    QStringList all;
    for (const Label& l : labels)
        all << QStringLiteral("%1 at (%2,%3 %4x%5)")
                   .arg(l.text)
                   .arg(l.rect.x())
                   .arg(l.rect.y())
                   .arg(l.rect.width())
                   .arg(l.rect.height());
    const QString context = QStringLiteral("%1 in a %2x%3 pane: %4")
                                .arg(what)
                                .arg(widget->width())
                                .arg(widget->height())
                                .arg(all.join(QStringLiteral(", ")));
    if (labels.size() < 2) {
        why = QStringLiteral("fewer than two tick labels on ") + context;
        return false;
    }
    for (size_t i = 0; i < labels.size(); ++i) {
        if (!widget->rect().contains(labels[i].rect)) {
            why = QStringLiteral("'%1' leaves the pane; ").arg(labels[i].text) + context;
            return false;
        }
        for (size_t j = i + 1; j < labels.size(); ++j)
            // At least 2 px apart: labels that touch read as one run of digits.
            if (labels[i].rect.adjusted(0, -1, 0, 1).intersects(labels[j].rect)) {
                why = QStringLiteral("'%1' and '%2' touch or overlap; ")
                          .arg(labels[i].text, labels[j].text)
                    + context;
                return false;
            }
    }
    return true;
}

QCPColorScale* colourScale(ScaleSpacePlot* plot)
{
    QCPLayoutInset* inset = plot->axisRect()->insetLayout();
    for (int i = 0; i < inset->elementCount(); ++i)
        if (auto* scale = qobject_cast<QCPColorScale*>(inset->elementAt(i)))
            return scale;
    return nullptr;
}

} // namespace

class TestLegibility : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
    void init() { QSettings().clear(); }
    void plotLabelsApartAtTheDefaultSize();
    void libraryClipPageLabelsApartAtTheDefaultSize();
    void nearStaticSpeedAxisNotClipped();
    void contactSheetOfAClipWithNoKeyposes();
    void filterBoxKeepsItsWidthAsTheCounterGrows();
};

void TestLegibility::plotLabelsApartAtTheDefaultSize()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", path);
    MainWindow w;
    w.setInteractive(false);
    w.show(); // the default size: no stored geometry (settings cleared)
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QCOMPARE(w.size(), QSize(1440, 940));
    QVERIFY(openAndWait(w, path));
    QString why;
    SpeedPlot* speed = w.clipView()->speedPlot();
    QVERIFY2(labelsLegible(tickLabels(speed->yAxis), speed, QStringLiteral("speed axis"), why),
        qPrintable(why));
    ScaleSpacePlot* scale = w.clipView()->scaleSpacePlot();
    QVERIFY2(labelsLegible(tickLabels(scale->yAxis), scale, QStringLiteral("scale axis"), why),
             qPrintable(why));
    QCPColorScale* colours = colourScale(scale);
    QVERIFY(colours);
    QVERIFY2(labelsLegible(tickLabels(colours->axis()), scale, QStringLiteral("colour scale"), why),
        qPrintable(why));
}

// The same panes on the library window's clip page, at that window's default size (smaller).
void TestLegibility::libraryClipPageLabelsApartAtTheDefaultSize()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString root = dir.filePath(QStringLiteral("lib"));
    QVERIFY(QDir().mkpath(root));
    QVERIFY(QFile::copy(source, QDir(root).filePath(QStringLiteral("07_01.bvh"))));
    LibraryWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QCOMPARE(w.size(), QSize(1280, 860));
    QSignalSpy indexed(&w, &LibraryWindow::indexingFinished);
    w.openLibrary(root);
    QVERIFY(QTest::qWaitFor([&] { return !indexed.isEmpty(); }, 120000));
    QCOMPARE(w.model()->rowCount(), 1);
    QSignalSpy opened(&w, &LibraryWindow::clipOpened);
    w.openClip(w.model()->clips().front().id);
    QVERIFY(QTest::qWaitFor([&] { return !opened.isEmpty(); }, 60000));
    QTest::qWait(400);
    QString why;
    SpeedPlot* speed = w.clipView()->speedPlot();
    QVERIFY2(labelsLegible(tickLabels(speed->yAxis), speed, QStringLiteral("speed axis"), why),
        qPrintable(why));
    ScaleSpacePlot* scale = w.clipView()->scaleSpacePlot();
    QVERIFY2(labelsLegible(tickLabels(scale->yAxis), scale, QStringLiteral("scale axis"), why),
             qPrintable(why));
    QCPColorScale* colours = colourScale(scale);
    QVERIFY(colours);
    QVERIFY2(labelsLegible(tickLabels(colours->axis()), scale, QStringLiteral("colour scale"), why),
        qPrintable(why));
}

void TestLegibility::nearStaticSpeedAxisNotClipped()
{
    KEYPOSE_QREQUIRE_MOCAP("bvh/07_01.bvh", source);
    QTemporaryDir dir;
    const QString path = nearStaticCopy(source, dir.path());
    QVERIFY(!path.isEmpty());
    MainWindow w;
    w.setInteractive(false);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openAndWait(w, path));
    SpeedPlot* speed = w.clipView()->speedPlot();
    QString why;
    QVERIFY2(labelsLegible(tickLabels(speed->yAxis), speed, QStringLiteral("speed axis"), why),
        qPrintable(why));
    const int left = leftAxisLabelLeft(speed->yAxis);
    QVERIFY2(left >= 0, qPrintable(QStringLiteral("the axis title starts at x = %1").arg(left)));
}

void TestLegibility::contactSheetOfAClipWithNoKeyposes()
{
    // A long real name (41 characters) on a near-static copy of that clip: no keyposes.
    KEYPOSE_QREQUIRE_MOCAP("bvh-other/bandainamco_dataset-1_walk_normal_001.bvh", source);
    QTemporaryDir dir;
    const QString path = nearStaticCopy(source, dir.path());
    QVERIFY(!path.isEmpty());
    const Clip clip = loadClip(path.toStdString());
    const Analysis analysis = analyze(clip);
    QVERIFY2(analysis.keyposes.empty(), "the near-static clip has no keyposes");
    const QString out = QDir(dir.path()).filePath(QStringLiteral("out"));
    const QStringList written = exportThumbnails(clip, analysis.keyposes, out, {}, true);
    QCOMPARE(written.size(), 1);
    const QImage sheet(written.front());
    QVERIFY(!sheet.isNull());
    // The title as docs/ui.md gives it, 16 px bold, with the sheet's 10 px margin either side.
    QFont font;
    font.setPixelSize(16);
    font.setBold(true);
    const QString title = QStringLiteral("%1 — no keyposes").arg(QFileInfo(path).fileName());
    const int needed = QFontMetrics(font).horizontalAdvance(title) + 2 * 10;
    QVERIFY2(sheet.width() >= needed,
        qPrintable(
            QStringLiteral("sheet %1 px wide, title needs %2").arg(sheet.width()).arg(needed)));
    // Under the 36 px title row: the "no keyposes" line drawn, dark pixels, not a blank page.
    int dark = 0;
    for (int y = 36; y < sheet.height(); ++y)
        for (int x = 0; x < sheet.width(); ++x)
            dark += qGray(sheet.pixel(x, y)) < 150;
    QVERIFY2(dark > 30, qPrintable(QStringLiteral("%1 dark pixels under the title").arg(dark)));
}

void TestLegibility::filterBoxKeepsItsWidthAsTheCounterGrows()
{
    LibraryWindow w;
    w.setInteractive(false);
    w.show(); // its default size
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    auto* text = w.findChild<QLineEdit*>(QStringLiteral("libraryFilterText"));
    auto* counts = w.findChild<QLabel*>(QStringLiteral("libraryCounts"));
    QVERIFY(text && counts);
    counts->setText(QStringLiteral("3 clips · 3 shown"));
    QTest::qWait(50);
    const int before = text->width();
    counts->setText(QStringLiteral("12,345 clips · 12,345 shown"));
    QTest::qWait(50);
    QCOMPARE(text->width(), before);
    QVERIFY2(counts->width() >= counts->sizeHint().width(), "the counter is not cut");
    QVERIFY(before >= text->fontMetrics().horizontalAdvance(text->placeholderText()) / 2);
}

QTEST_MAIN(TestLegibility)
#include "test_legibility.moc"
