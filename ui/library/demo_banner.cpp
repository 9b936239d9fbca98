#include "ui/library/demo_banner.h"

#include "core/demo/demo_library.h"
#include "core/evaluation/truth.h"
#include "core/library/library.h"
#include "ui/library/library_window.h"

#include <QDir>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QStandardPaths>
#include <QToolBar>
#include <QToolButton>
#include <exception>
#include <filesystem>

namespace keypose::ui {

QString demoLibraryDir()
{
    return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
        .filePath(QStringLiteral("demo-library"));
}

QString prepareDemoLibrary(QString* error)
{
    const QString dir = demoLibraryDir();
    try {
        demo::ensureDemoLibrary(QDir::toNativeSeparators(dir).toStdString());
        return dir;
    } catch (const std::exception& e) {
        if (error)
            *error = QStringLiteral("Could not write the demo library to %1: %2")
                         .arg(QDir::toNativeSeparators(dir), QString::fromUtf8(e.what()));
        return {};
    }
}

bool isDemoLibraryDir(const QString& dir)
{
    return !dir.isEmpty() && demo::isDemoLibrary(dir.toStdString());
}

QString startupLibrary(QString* error)
{
    const QStringList recent = LibraryWindow::recentLibraries();
    if (!recent.isEmpty() && QFileInfo(recent.first()).isDir()) {
        // A demo library is brought up to date before it is reopened.
        if (isDemoLibraryDir(recent.first()) && recent.first() == demoLibraryDir())
            return prepareDemoLibrary(error);
        return recent.first();
    }
    return prepareDemoLibrary(error);
}

DemoBanner::DemoBanner(QWidget* parent)
    : QWidget(parent)
{
    setObjectName(QStringLiteral("demoBanner"));
    // An information strip: pale yellow with dark text and a rule below, whatever the style's
    // colours (a tool bar's style would otherwise paint over a palette).
    setAttribute(Qt::WA_StyledBackground);
    setStyleSheet(QStringLiteral("#demoBanner { background: #fff3c4; border: 1px solid #e6d38a; "
                                 "border-radius: 3px; } #demoBanner QLabel { color: #3a3014; }"));
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(10, 3, 4, 3);
    m_label = new QLabel(this);
    m_label->setObjectName(QStringLiteral("demoBannerText"));
    m_label->setTextFormat(Qt::RichText);
    // One line, short enough to fit the window's narrowest width with the buttons, so that the
    // banner never widens the window (the test checks it).
    m_label->setText(tr("<b>Demo library</b>: generated clips with exact ground truth. Your own "
                        "clips: <b>File ▸ Open Folder…</b>, drag a folder onto the window, or "
                        "<code>keypose DIR</code>"));
    auto* open = new QPushButton(tr("Open Folder…"), this);
    open->setObjectName(QStringLiteral("demoBannerOpen"));
    auto* close = new QToolButton(this);
    close->setText(QStringLiteral("✕"));
    close->setToolTip(tr("Hide this banner"));
    close->setAutoRaise(true);
    layout->addWidget(m_label, 1);
    layout->addWidget(open);
    layout->addWidget(close);
    connect(open, &QPushButton::clicked, this, &DemoBanner::openFolderClicked);
    connect(close, &QToolButton::clicked, this, [this] {
        if (parentWidget())
            parentWidget()->hide(); // the tool bar that holds it
    });
}

QString DemoBanner::text() const
{
    return m_label->text();
}

int importDemoTruth(library::Library& lib)
{
    int stored = 0;
    for (const library::ClipRow& row : lib.clips()) {
        try {
            if (lib.truth(row.id))
                continue; // the person's own marks win
            const std::string file = truthPathFor(lib.absolutePath(row));
            if (!std::filesystem::exists(file))
                continue;
            lib.setTruth(row.id, loadTruth(file));
            ++stored;
        } catch (const std::exception&) { // a damaged file or a busy database: skip it
        }
    }
    return stored;
}

DemoBanner* attachDemoBanner(LibraryWindow* window)
{
    // A fixed tool bar: above the pages without a hunk in the window's own layout.
    auto* bar = new QToolBar(window);
    bar->setObjectName(QStringLiteral("demoBannerBar"));
    bar->setMovable(false);
    bar->setFloatable(false);
    bar->toggleViewAction()->setVisible(false);
    bar->setContentsMargins(0, 0, 0, 0);
    auto* banner = new DemoBanner(bar);
    bar->addWidget(banner);
    window->addToolBar(Qt::TopToolBarArea, bar);
    bar->hide();
    QObject::connect(
        banner, &DemoBanner::openFolderClicked, window, &LibraryWindow::showOpenFolderDialog);
    QObject::connect(window, &LibraryWindow::libraryOpened, bar,
        [window, bar] { bar->setVisible(isDemoLibraryDir(window->root())); });
    // The generator's truth, so that the clip view scores each demo clip at once.
    QObject::connect(window, &LibraryWindow::indexingFinished, bar, [window] {
        if (window->library() && isDemoLibraryDir(window->root()))
            importDemoTruth(*window->library());
    });
    return banner;
}

} // namespace keypose::ui
