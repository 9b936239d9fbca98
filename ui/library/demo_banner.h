// The demo library in the app (issue 21): where it lives (the per-user data folder), writing it
// when it is missing or of an older generator, which library a start with no argument opens,
// and the slim banner a library window shows while it holds the demo library.
#pragma once

#include <QString>
#include <QWidget>

class QLabel;

namespace keypose::library {
class Library;
}

namespace keypose::ui {

class LibraryWindow;

// QStandardPaths::AppDataLocation/demo-library.
QString demoLibraryDir();
// Writes the demo library into demoLibraryDir() unless it is current (core/demo). Returns the
// folder, or an empty string with `error` set when it cannot be written.
QString prepareDemoLibrary(QString* error = nullptr);
// True when `dir` holds a demo library (its README.txt says so).
bool isDemoLibraryDir(const QString& dir);

// What `keypose` with no argument opens: the last library (LibraryWindow::recentLibraries())
// while its folder exists, else the demo library, prepared. Empty with `error` set when neither.
QString startupLibrary(QString* error = nullptr);

// "This is a demo library … open your own folder with …": a slim strip with an Open Folder
// button and a close button.
class DemoBanner : public QWidget {
    Q_OBJECT
public:
    explicit DemoBanner(QWidget* parent = nullptr);
    QString text() const;
signals:
    void openFolderClicked();

private:
    QLabel* m_label = nullptr;
};

// Stores each clip's "<clip>.truth.json" (beside it) as its truth in library.db when the clip
// has none there yet (one transaction each). Returns how many were stored.
int importDemoTruth(library::Library& lib);

// Gives `window` a DemoBanner above its pages, shown whenever the library it opens is the demo
// library and hidden otherwise; after indexing the demo library, importDemoTruth. Returns the
// banner.
DemoBanner* attachDemoBanner(LibraryWindow* window);

} // namespace keypose::ui
