#include "ui/dialogs/help_menu.h"

#include <QAction>
#include <QApplication>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFile>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QKeySequence>
#include <QLineEdit>
#include <QListWidget>
#include <QMainWindow>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QSet>
#include <QSplitter>
#include <QTableWidget>
#include <QTextBrowser>
#include <QVBoxLayout>

namespace keypose::ui {

namespace {

const char* const kShortcutsName = "helpShortcuts";
const char* const kDocumentationName = "helpDocumentation";

QString plain(QString text)
{
    text.remove(QLatin1Char('&'));
    return text.remove(QStringLiteral("…")).trimmed();
}

QString keysOf(const QAction* a)
{
    QStringList keys;
    for (const QKeySequence& k : a->shortcuts())
        if (!k.isEmpty())
            keys << k.toString(QKeySequence::NativeText);
    return keys.join(QStringLiteral(", "));
}

void collect(const QMenu* menu, const QString& path, QVector<ShortcutEntry>& out,
             QSet<const QAction*>& seen, QSet<QString>& listed)
{
    for (const QAction* a : menu->actions()) {
        if (a->isSeparator())
            continue;
        if (a->menu()) {
            collect(a->menu(), path + QStringLiteral(" ▸ ") + plain(a->text()), out, seen, listed);
            continue;
        }
        seen.insert(a);
        const QString keys = keysOf(a);
        const QString key = plain(a->text()) + QLatin1Char('\n') + keys;
        if (keys.isEmpty() || listed.contains(key))
            continue;
        listed.insert(key);
        out.push_back({path, plain(a->text()), keys});
    }
}

QDialog* makeShortcutsDialog(QMainWindow* window)
{
    auto* dialog = new QDialog(window);
    dialog->setObjectName(QLatin1String(kShortcutsName));
    dialog->setWindowTitle(QObject::tr("Keyboard Shortcuts"));
    dialog->resize(620, 640);
    auto* layout = new QVBoxLayout(dialog);
    auto* filter = new QLineEdit(dialog);
    filter->setPlaceholderText(QObject::tr("Filter (action, menu or key)"));
    filter->setClearButtonEnabled(true);
    auto* table = new QTableWidget(0, 3, dialog);
    table->setObjectName(QStringLiteral("shortcutsTable"));
    table->setHorizontalHeaderLabels(
        {QObject::tr("Action"), QObject::tr("Shortcut"), QObject::tr("Menu")});
    table->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
    table->horizontalHeader()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
    table->horizontalHeader()->setSectionResizeMode(2, QHeaderView::ResizeToContents);
    table->verticalHeader()->hide();
    table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table->setSelectionBehavior(QAbstractItemView::SelectRows);
    table->setAlternatingRowColors(true);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, dialog);
    QObject::connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::close);
    layout->addWidget(filter);
    layout->addWidget(table, 1);
    layout->addWidget(buttons);
    QObject::connect(filter, &QLineEdit::textChanged, table, [table](const QString& text) {
        for (int r = 0; r < table->rowCount(); ++r) {
            bool match = text.isEmpty();
            for (int c = 0; c < 3 && !match; ++c)
                match = table->item(r, c)->text().contains(text, Qt::CaseInsensitive);
            table->setRowHidden(r, !match);
        }
    });
    return dialog;
}

void fillShortcuts(QMainWindow* window, QDialog* dialog)
{
    auto* table = dialog->findChild<QTableWidget*>(QStringLiteral("shortcutsTable"));
    const QVector<ShortcutEntry> entries = shortcutsOf(window);
    table->setRowCount(int(entries.size()));
    for (int r = 0; r < int(entries.size()); ++r) {
        table->setItem(r, 0, new QTableWidgetItem(entries[r].action));
        table->setItem(r, 1, new QTableWidgetItem(entries[r].keys));
        table->setItem(r, 2, new QTableWidgetItem(entries[r].menu.isEmpty()
                                                      ? QObject::tr("(no menu)")
                                                      : entries[r].menu));
    }
}

QDialog* makeDocumentationDialog(QMainWindow* window)
{
    auto* dialog = new QDialog(window);
    dialog->setObjectName(QLatin1String(kDocumentationName));
    dialog->setWindowTitle(QObject::tr("Keypose Documentation"));
    dialog->resize(1000, 760);
    auto* layout = new QVBoxLayout(dialog);
    auto* split = new QSplitter(dialog);
    auto* pages = new QListWidget(split);
    pages->setObjectName(QStringLiteral("documentationPages"));
    auto* browser = new QTextBrowser(split);
    browser->setObjectName(QStringLiteral("documentationBrowser"));
    browser->setOpenExternalLinks(true);
    // Relative links between the pages (README's docs/x.md, the pages' x.md) resolve in the
    // resources.
    browser->setSearchPaths({QStringLiteral(":/keypose/docs"), QStringLiteral(":/keypose/docs/docs")});
    split->addWidget(pages);
    split->addWidget(browser);
    split->setStretchFactor(1, 1);
    split->setSizes({200, 800});
    layout->addWidget(split, 1);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, dialog);
    QObject::connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::close);
    layout->addWidget(buttons);
    const QVector<DocPage> docs = documentationPages();
    for (const DocPage& d : docs)
        pages->addItem(d.title);
    QObject::connect(pages, &QListWidget::currentRowChanged, browser, [browser, docs](int row) {
        if (row < 0 || row >= int(docs.size()))
            return;
        QFile f(docs[row].path);
        if (!f.open(QIODevice::ReadOnly)) {
            browser->setPlainText(QObject::tr("%1 is missing from this build.").arg(docs[row].path));
            return;
        }
        browser->setMarkdown(QString::fromUtf8(f.readAll()));
    });
    pages->setCurrentRow(0);
    return dialog;
}

QDialog* dialogOf(QMainWindow* window, const char* name)
{
    return window->findChild<QDialog*>(QLatin1String(name), Qt::FindDirectChildrenOnly);
}

void showNonModal(QDialog* dialog)
{
    dialog->show();
    dialog->raise();
    dialog->activateWindow();
}

}  // namespace

QVector<ShortcutEntry> shortcutsOf(const QMainWindow* window)
{
    QVector<ShortcutEntry> out;
    QSet<const QAction*> seen;
    QSet<QString> listed;
    for (const QAction* top : window->menuBar()->actions())
        if (top->menu())
            collect(top->menu(), plain(top->text()), out, seen, listed);
    // Actions that only live on a widget (keys of a view, of a page) come last.
    for (const QAction* a : window->findChildren<QAction*>()) {
        if (seen.contains(a) || a->menu() || a->isSeparator())
            continue;
        const QString keys = keysOf(a);
        const QString key = plain(a->text()) + QLatin1Char('\n') + keys;
        if (keys.isEmpty() || plain(a->text()).isEmpty() || listed.contains(key))
            continue;
        listed.insert(key);
        out.push_back({QString(), plain(a->text()), keys});
    }
    return out;
}

QVector<DocPage> documentationPages()
{
    return {
        {QStringLiteral(":/keypose/docs/README.md"), QObject::tr("Getting started")},
        {QStringLiteral(":/keypose/docs/docs/ui.md"), QObject::tr("The clip window")},
        {QStringLiteral(":/keypose/docs/docs/library_ui.md"), QObject::tr("The library window")},
        {QStringLiteral(":/keypose/docs/docs/library.md"), QObject::tr("The library index")},
        {QStringLiteral(":/keypose/docs/docs/formats.md"), QObject::tr("File formats")},
        {QStringLiteral(":/keypose/docs/docs/method.md"), QObject::tr("The method")},
        {QStringLiteral(":/keypose/docs/docs/results.md"), QObject::tr("Results")},
    };
}

QDialog* shortcutsDialog(QMainWindow* window) { return dialogOf(window, kShortcutsName); }
QDialog* documentationDialog(QMainWindow* window) { return dialogOf(window, kDocumentationName); }

void showAbout(QWidget* parent)
{
    QMessageBox::about(parent, QObject::tr("About Keypose"),
        QObject::tr("<h3>Keypose %1</h3><p>A browser for motion-capture clips and libraries "
                    "built around an adaptive keypose extractor: candidates are minima of the "
                    "body's speed, rated by how far they persist across a bank of smoothing "
                    "scales.</p><p>Formats: BVH, ASF/AMC, glTF 2.0, C3D.</p>")
            .arg(QCoreApplication::applicationVersion()));
}

QMenu* addHelpMenu(QMainWindow* window)
{
    QMenu* help = window->menuBar()->addMenu(QObject::tr("&Help"));
    QAction* keys = help->addAction(QObject::tr("&Keyboard Shortcuts"), window, [window] {
        QDialog* d = shortcutsDialog(window);
        if (!d)
            d = makeShortcutsDialog(window);
        fillShortcuts(window, d);  // read again: menus change (recent files, pages)
        showNonModal(d);
    });
    keys->setObjectName(QStringLiteral("actionHelpShortcuts"));
    keys->setShortcut(QKeySequence::HelpContents);  // F1
    keys->setShortcutContext(Qt::WindowShortcut);
    QAction* docs = help->addAction(QObject::tr("&Documentation"), window, [window] {
        QDialog* d = documentationDialog(window);
        showNonModal(d ? d : makeDocumentationDialog(window));
    });
    docs->setObjectName(QStringLiteral("actionHelpDocumentation"));
    help->addSeparator();
    QAction* about = help->addAction(QObject::tr("&About Keypose"), window,
                                     [window] { showAbout(window); });
    about->setObjectName(QStringLiteral("actionAbout"));
    about->setMenuRole(QAction::AboutRole);
    QAction* aboutQt = help->addAction(QObject::tr("About &Qt"), qApp, &QApplication::aboutQt);
    aboutQt->setObjectName(QStringLiteral("actionAboutQt"));
    aboutQt->setMenuRole(QAction::AboutQtRole);
    return help;
}

}  // namespace keypose::ui
