// keypose: the desktop app. `keypose CLIP` opens a clip, `keypose DIR` opens a folder as a library
// (ui/library); with no argument the last library, or on the first run the generated demo
// library (ui/library/demo_banner.h); `--demo` the demo library, `--demo-clip` the built-in walk.
// --screenshot FILE grabs the window once the clip is drawn, or once the library is indexed and
// its visible tiles are drawn (for docs and visual checks).
#include "ui/library/demo_banner.h"
#include "ui/library/library_drawn.h"
#include "ui/library/library_window.h"
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/session/clip_view.h"
#include "ui/views/ranking_view.h"
#include "ui/views/time_plot.h"

#ifdef KEYPOSE_HAVE_RENDER
#include "ui/render/gl_format.h"
#endif

#include <QApplication>
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QFileInfo>
#include <QTimer>
#include <cstdio>

int main(int argc, char** argv)
{
#ifdef KEYPOSE_HAVE_RENDER
    keypose::ui::setDefaultSurfaceFormat();
#endif
    QCommandLineParser parser;
    parser.setApplicationDescription(
        QStringLiteral("Browse a motion-capture clip and its automatically extracted keyposes."));
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(QStringLiteral("clip"),
                                 QStringLiteral("A .bvh or .amc file (default: the demo walk)."),
                                 QStringLiteral("[clip]"));
    QCommandLineOption asf(QStringLiteral("asf"), QStringLiteral("Skeleton for an .amc clip."),
                           QStringLiteral("file"));
    QCommandLineOption screenshot(QStringLiteral("screenshot"),
                                  QStringLiteral("Save a picture of the window and quit."),
                                  QStringLiteral("png"));
    QCommandLineOption size(QStringLiteral("size"), QStringLiteral("Window size, WxH."),
                            QStringLiteral("WxH"));
    QCommandLineOption frame(QStringLiteral("frame"), QStringLiteral("Start at this frame."),
                             QStringLiteral("n"));
    QCommandLineOption select(QStringLiteral("select"),
                              QStringLiteral("Select this ranking row (1 = strongest)."),
                              QStringLiteral("rank"));
    QCommandLineOption db(QStringLiteral("db"),
                          QStringLiteral("With a folder: keep its library databases in DIR."),
                          QStringLiteral("dir"));
    QCommandLineOption demo(QStringLiteral("demo"),
                            QStringLiteral("Open the demo library (generated clips with exact "
                                           "ground truth, written once per user)."));
    QCommandLineOption demoClip(QStringLiteral("demo-clip"),
                                QStringLiteral("Open the built-in demo walk in the clip window."));
    QCommandLineOption span(QStringLiteral("span"),
                            QStringLiteral("Zoom the time panes to this many seconds around the "
                                           "start frame."),
                            QStringLiteral("seconds"));
    parser.addOptions({asf, screenshot, size, frame, select, db, demo, demoClip, span});
    const auto names = [] {
        QCoreApplication::setOrganizationName(QStringLiteral("Keypose"));
        QCoreApplication::setApplicationName(QStringLiteral("keypose"));
        QCoreApplication::setApplicationVersion(QStringLiteral(KEYPOSE_VERSION));
    };
    // --help and --version need no display: answered by a QCoreApplication, before the
    // QApplication that aborts when there is none (issue 15).
    for (int i = 1; i < argc; ++i) {
        const QByteArray arg(argv[i]);
        if (arg == "--help" || arg == "-h" || arg == "-?" || arg == "--help-all"
            || arg == "--version" || arg == "-v") {
            QCoreApplication core(argc, argv);
            names();
            parser.process(core); // prints and exits
            return 0;
        }
    }

    QApplication app(argc, argv);
    names();
    QApplication::setApplicationDisplayName(QStringLiteral("Keypose"));
    QApplication::setDesktopFileName(QStringLiteral("keypose"));
    QApplication::setWindowIcon(QIcon(QStringLiteral(":/keypose/keypose.svg")));
    parser.process(app);

    // A folder is a library (docs/library.md); no argument: the last library, else the demo one.
    const QStringList positional = parser.positionalArguments();
    QString libraryDir;
    QString demoError;
    if (!positional.isEmpty() && QFileInfo(positional.first()).isDir())
        libraryDir = QFileInfo(positional.first()).absoluteFilePath();
    else if (parser.isSet(demo))
        libraryDir = keypose::ui::prepareDemoLibrary(&demoError);
    else if (positional.isEmpty() && !parser.isSet(demoClip))
        libraryDir = keypose::ui::startupLibrary(&demoError);
    if (!demoError.isEmpty())
        std::fprintf(stderr, "keypose: %s\n", qPrintable(demoError));
    if (!libraryDir.isEmpty()) {
        keypose::ui::LibraryWindow library;
        if (parser.isSet(size)) {
            const QStringList wh = parser.value(size).split('x');
            if (wh.size() == 2)
                library.resize(wh[0].toInt(), wh[1].toInt());
        }
        if (parser.isSet(screenshot)) {
            library.setInteractive(false);
            const QString file = parser.value(screenshot);
            keypose::ui::whenLibraryDrawn(&library, [&library, file] {
                const bool ok = library.grab().save(file);
                std::fprintf(ok ? stdout : stderr, "%s %s\n", ok ? "wrote" : "could not write",
                             qPrintable(file));
                QApplication::exit(ok ? 0 : 1);
            });
        }
        library.openLibrary(libraryDir, parser.value(db));
        library.show();
        return app.exec();
    }

    keypose::ui::MainWindow window;
    window.setFolderOpener(
        [](const QString& dir) { keypose::ui::LibraryWindow::openInNewWindow(dir); });
    if (parser.isSet(size)) {
        const QStringList wh = parser.value(size).split('x');
        if (wh.size() == 2)
            window.resize(wh[0].toInt(), wh[1].toInt());
    }
    const bool shooting = parser.isSet(screenshot);
    if (shooting)
        window.setInteractive(false);

    QObject::connect(&window, &keypose::ui::MainWindow::clipReady, &window, [&] {
        if (parser.isSet(select)) {
            const int row = parser.value(select).toInt() - 1;
            window.clipView()->rankingView()->selectRow(row);
        }
        if (parser.isSet(frame))
            window.clipDocument()->playback()->seekFrame(parser.value(frame).toInt());
        if (parser.isSet(span)) {
            keypose::ui::TimeAxisGroup* axis = window.clipView()->timeAxis();
            const double seconds = parser.value(span).toDouble();
            const double at = window.clipDocument()->document()->analysis()->timeOf(
                window.clipDocument()->playback()->frame());
            axis->setRange(QCPRange(at - seconds / 2, at + seconds / 2));
        }
    });
    if (shooting) {
        const QString file = parser.value(screenshot);
        auto shoot = [&window, file] {
            // Let the plots' queued replots and the strip's thumbnails land first.
            QTimer::singleShot(1200, &window, [&window, file] {
                const bool ok = window.snapshot().save(file);
                std::fprintf(ok ? stdout : stderr, "%s %s\n", ok ? "wrote" : "could not write",
                             qPrintable(file));
                QApplication::exit(ok ? 0 : 1);
            });
        };
        QObject::connect(&window, &keypose::ui::MainWindow::firstFrameDrawn, &window, shoot);
        QObject::connect(&window, &keypose::ui::MainWindow::loadFailed, &window,
                         [](const QString& message) {
                             std::fprintf(stderr, "%s\n", qPrintable(message));
                             QApplication::exit(2);
                         });
    }

    // Start loading before showing: the clip is read and analysed on a worker thread while the
    // UI thread creates the window and its GL context.
    const QStringList args = parser.positionalArguments();
    if (args.isEmpty())
        window.clipDocument()->openDemo();
    else
        window.openClip(QFileInfo(args.first()).absoluteFilePath(), parser.value(asf));
    window.show();
    return app.exec();
}
