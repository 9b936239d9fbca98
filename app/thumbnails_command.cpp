#include "app/thumbnails_command.h"

#include "core/keypose/edits.h"
#include "core/keypose/extractor.h"
#include "ui/export/thumbnail_renderer.h"
#include "ui/render/gl_format.h"

#include <QGuiApplication>
#include <iostream>
#include <memory>

namespace keypose {

int runThumbnailsCommand(const std::string& clipPath, const std::string& outDir, int width,
    int height, bool sheet, const LoadOptions& loadOptions, const Params& params)
{
    // A GUI application object is needed for GL; make one for the CLI if nobody has.
    std::unique_ptr<QGuiApplication> app;
    if (!QCoreApplication::instance()) {
        ui::setDefaultSurfaceFormat();
        static int argc = 1;
        static char name[] = "keypose-cli";
        static char* argv[] = { name, nullptr };
        app = std::make_unique<QGuiApplication>(argc, argv);
    }
    if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
        std::cerr << clipPath << ": error: thumbnail size " << width << "x" << height
                  << " is out of range (1..8192)\n";
        return 1;
    }
    try {
        const Clip clip = loadClip(clipPath, loadOptions);
        const Analysis analysis = analyze(clip, params);
        const std::string sidecar = sidecarPath(clipPath);
        const std::vector<int> frames = applyEdits(analysis.keyposes, loadEdits(sidecar));
        ui::ThumbnailOptions options;
        options.size = QSize(width, height);
        const QStringList written
            = ui::exportThumbnails(clip, frames, QString::fromStdString(outDir), options, sheet);
        for (const QString& f : written)
            std::cout << f.toStdString() << '\n';
        return 0;
    } catch (const ParseError& e) {
        std::cerr << e.what() << '\n'; // already "file:line:column: error: message"
    } catch (const std::exception& e) {
        std::cerr << clipPath << ": error: " << e.what() << '\n';
    }
    return 1;
}

} // namespace keypose
