// The Help menu of both windows (issue 17): Keyboard Shortcuts (F1) lists the windows' actions
// with their keys, read from the window; Documentation shows the built-in user guide. The
// expected entries below are written by hand from the menus the windows are meant to have.
// Needs a GL context for the clip window's 3-D view: run under Xvfb (label "gl").
#include "ui/dialogs/help_menu.h"
#include "ui/library/library_window.h"
#include "ui/main_window.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QAction>
#include <QApplication>
#include <QDialog>
#include <QFile>
#include <QListWidget>
#include <QMenuBar>
#include <QTableWidget>
#include <QTextBrowser>
#include <QtTest>

using namespace keypose::ui;

namespace {

bool listed(const QVector<ShortcutEntry>& entries, const QString& action, const QString& keys)
{
    for (const ShortcutEntry& e : entries)
        if (e.action == action && e.keys.split(QStringLiteral(", ")).contains(keys))
            return true;
    return false;
}

QString dump(const QVector<ShortcutEntry>& entries)
{
    QStringList out;
    for (const ShortcutEntry& e : entries)
        out << e.menu + QStringLiteral(" | ") + e.action + QStringLiteral(" | ") + e.keys;
    return out.join(QLatin1Char('\n'));
}

QMenu* menuNamed(QMainWindow& w, const QString& title)
{
    for (QAction* a : w.menuBar()->actions())
        if (a->menu() && a->text().remove(QLatin1Char('&')) == title)
            return a->menu();
    return nullptr;
}

}  // namespace

class TestHelpMenu : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
    void libraryWindowListsItsShortcuts();
    void clipWindowListsItsShortcuts();
    void documentationShowsEveryPage();
};

void TestHelpMenu::libraryWindowListsItsShortcuts()
{
    LibraryWindow w;
    QVERIFY(menuNamed(w, QStringLiteral("Help")));
    const QVector<ShortcutEntry> entries = shortcutsOf(&w);
    const std::pair<const char*, const char*> expected[] = {
        {"Keyboard Shortcuts", "F1"}, {"Grid", "Ctrl+1"}, {"Table", "Ctrl+2"},
        {"Larger Tiles", "Ctrl+="}, {"Smaller Tiles", "Ctrl+-"}, {"Default Tile Size", "Ctrl+0"},
        {"Quit", "Ctrl+Q"}, {"Select All", "Ctrl+A"}};
    for (const auto& [action, keys] : expected)
        QVERIFY2(listed(entries, QLatin1String(action), QLatin1String(keys)),
                 qPrintable(QStringLiteral("%1 (%2) missing from:\n%3")
                                .arg(QLatin1String(action), QLatin1String(keys), dump(entries))));
    // Each listed once, even where an action is both in a menu and on a page.
    QSet<QString> seen;
    for (const ShortcutEntry& e : entries) {
        QVERIFY2(!seen.contains(e.action + e.keys), qPrintable(e.action));
        seen.insert(e.action + e.keys);
    }
    // F1 opens the list, non-modal, with one row per entry.
    QAction* f1 = w.findChild<QAction*>(QStringLiteral("actionHelpShortcuts"));
    QVERIFY(f1);
    QCOMPARE(f1->shortcut(), QKeySequence(Qt::Key_F1));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    f1->trigger();
    QDialog* d = shortcutsDialog(&w);
    QVERIFY(d && d->isVisible() && !d->isModal());
    auto* table = d->findChild<QTableWidget*>(QStringLiteral("shortcutsTable"));
    QVERIFY(table);
    QCOMPARE(table->rowCount(), int(entries.size()));
}

void TestHelpMenu::clipWindowListsItsShortcuts()
{
    MainWindow w;
    QVERIFY(menuNamed(w, QStringLiteral("Help")));
    const QVector<ShortcutEntry> entries = shortcutsOf(&w);
    for (const auto& [action, keys] : {std::pair {"Open", "Ctrl+O"}, {"Keyboard Shortcuts", "F1"},
                                       {"Quit", "Ctrl+Q"}})
        QVERIFY2(listed(entries, QLatin1String(action), QLatin1String(keys)),
                 qPrintable(QStringLiteral("%1 (%2) missing from:\n%3")
                                .arg(QLatin1String(action), QLatin1String(keys), dump(entries))));
    QVERIFY2(entries.size() >= 15, qPrintable(dump(entries)));  // the clip window has many keys
    QVERIFY(w.findChild<QAction*>(QStringLiteral("actionAbout")));
}

void TestHelpMenu::documentationShowsEveryPage()
{
    LibraryWindow w;
    const QVector<DocPage> pages = documentationPages();
    QVERIFY(pages.size() >= 5);
    for (const DocPage& p : pages)
        QVERIFY2(QFile::exists(p.path), qPrintable(p.path));  // built into the program
    w.findChild<QAction*>(QStringLiteral("actionHelpDocumentation"))->trigger();
    QDialog* d = documentationDialog(&w);
    QVERIFY(d && d->isVisible());
    auto* list = d->findChild<QListWidget*>(QStringLiteral("documentationPages"));
    auto* browser = d->findChild<QTextBrowser*>(QStringLiteral("documentationBrowser"));
    QVERIFY(list && browser);
    QCOMPARE(list->count(), int(pages.size()));
    // Each page drawn from its Markdown: its first heading's text is there, its '#' is not.
    for (int i = 0; i < list->count(); ++i) {
        list->setCurrentRow(i);
        QFile f(pages[i].path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QString first = QString::fromUtf8(f.readLine()).trimmed();
        QVERIFY(first.startsWith(QLatin1Char('#')));
        const QString heading = first.mid(first.indexOf(QLatin1Char(' ')) + 1);
        const QString shown = browser->toPlainText();
        QVERIFY2(shown.startsWith(heading), qPrintable(pages[i].path + ": " + shown.left(80)));
    }
}

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("KeyposeTest"));
    QApplication::setApplicationName(QStringLiteral("keypose-help-test"));
    TestHelpMenu test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_help_menu.moc"
