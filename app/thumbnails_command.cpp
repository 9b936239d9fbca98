#include "app/thumbnails_command.h"

#include "app/escape_text.h"
#include "core/clipdata/clip_alignment.h"
#include "app/stop_signal.h"
#include "core/clipdata/clip_pipeline.h"
#include "core/clipdata/folder_home.h"
#include "core/keypose/edits.h"
#include "core/library/library_home.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/upright.h"
#include "core/library/library.h"
#include "ui/export/aligned_sheet.h"
#include "ui/export/thumbnail_renderer.h"
#include "ui/render/gl_format.h"
#include "ui/render/headless_gl.h"

#include <QDir>
#include <QGuiApplication>
#include <QSaveFile>
#include <QBuffer>
#include <filesystem>
#include <iostream>
#include <memory>

namespace keypose {
namespace {

// A GUI application object is needed for GL; made for the CLI if nobody has. With no display
// (a server, CI) it renders through EGL without a window system instead of aborting; throws
// std::runtime_error when there is no EGL either.
std::unique_ptr<QGuiApplication> makeGuiApplication()
{
    if (QCoreApplication::instance())
        return {};
    if (ui::displayMissing())
        ui::selectHeadlessPlatform();
    else
        ui::setDefaultSurfaceFormat();
    static int argc = 1;
    static char name[] = "keypose-cli";
    static char* argv[] = { name, nullptr };
    return std::make_unique<QGuiApplication>(argc, argv);
}

// makeGuiApplication(), or the error on stderr and false.
bool ensureGuiApplication(std::unique_ptr<QGuiApplication>& app)
{
    try {
        app = makeGuiApplication();
        return true;
    } catch (const std::exception& e) {
        std::cerr << "keypose-cli: error: " << e.what() << '\n';
        return false;
    }
}

} // namespace

int runThumbnailsCommand(const std::string& clipPath, const std::string& outDir, int width,
    int height, bool sheet, const LoadOptions& loadOptions, const Params& params)
{
    std::unique_ptr<QGuiApplication> app;
    if (!ensureGuiApplication(app))
        return 1;
    if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
        std::cerr << clipPath << ": error: thumbnail size " << width << "x" << height
                  << " is out of range (1..8192)\n";
        return 1;
    }
    try {
        // The one pipeline (core/clipdata/clip_pipeline): load, analyse, upright for drawing.
        FolderHomeOptions homeOptions;
        homeOptions.load = loadOptions;
        const FolderHome home(std::move(homeOptions));
        const ClipRef ref(clipPath);
        PipelineOptions pipeline;
        pipeline.upright = true;
        const OpenedClip opened = openClip(home, ref, params, pipeline);
        const std::vector<int> frames = applyEdits(opened.analysis->keyposes, home.edits(ref));
        ui::ThumbnailOptions options;
        options.size = QSize(width, height);
        const QStringList written = ui::exportThumbnails(
            *opened.drawClip, frames, QString::fromStdString(outDir), options, sheet);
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

int runLibraryThumbnailsCommand(const std::string& libraryDir, const std::string& dbDir,
    const std::string& outDir, int width, int height, bool sheet)
{
    std::unique_ptr<QGuiApplication> app;
    if (!ensureGuiApplication(app))
        return 1;
    std::unique_ptr<library::Library> lib;
    try {
        lib = library::Library::open(libraryDir, dbDir);
    } catch (const std::exception& e) {
        std::cerr << "keypose-cli: " << e.what() << '\n';
        return 2;
    }
    const library::LibraryHome home(std::shared_ptr<library::Library>(std::move(lib)));
    ui::ThumbnailOptions options;
    options.size = QSize(width, height);
    int failures = 0;
    cli::installStopHandlers(); // stops between clips; PNGs already written stay
    for (const library::ClipRow& row : home.library()->clips()) {
        if (cli::stopRequested())
            return cli::stopExitCode();
        const std::string name = cli::escapeText(row.relPath);
        if (row.missing || !row.analysed) {
            const std::string why = row.missing ? "missing"
                : row.problem.empty()           ? "not analysed yet (run keypose-cli index)"
                                                : cli::escapeText(row.problem);
            std::cerr << name << ": skipped: " << why << '\n';
            continue;
        }
        try {
            namespace fs = std::filesystem;
            // A path from library.db must stay inside --out (a crafted "../../x.bvh" would write
            // elsewhere) and inside the library (Library::load refuses it too).
            const std::string rel = fs::path(row.relPath).replace_extension().generic_string();
            if (!library::insideRoot(outDir, rel))
                throw library::LibraryError(
                    "invalid clip: its stored path leads outside the library and --out (skipped)");
            // Library::load (LibraryHome, the pipeline's load step): a regular file inside the
            // library, at the clip's frame rate.
            const Clip clip = uprightForDrawing(loadStep(home, home.refOf(row), {}));
            const fs::path dir = fs::path(outDir) / rel;
            const QStringList written = ui::exportThumbnails(
                clip, row.keyposes, QString::fromStdString(dir.string()), options, sheet);
            for (const QString& f : written)
                std::cout << f.toStdString() << '\n';
        } catch (const std::exception& e) {
            std::cerr << name << ": error: " << cli::escapeText(e.what()) << '\n';
            ++failures;
        }
    }
    return failures ? 1 : 0;
}

int runAlignedThumbnailsCommand(const std::vector<std::string>& clips, const std::string& outDir,
    int width, int height, bool mirror, const LoadOptions& loadOptions, const Params& params)
{
    std::unique_ptr<QGuiApplication> app;
    if (!ensureGuiApplication(app))
        return 1;
    std::vector<AlignmentInput> inputs;
    FolderHomeOptions homeOptions;
    homeOptions.load = loadOptions;
    const FolderHome home(std::move(homeOptions));
    for (const std::string& path : clips) {
        try {
            inputs.push_back(openForAlignment(home, ClipRef(path), params));
        } catch (const ParseError& e) {
            std::cerr << e.what() << '\n';
            return 1;
        } catch (const std::exception& e) {
            std::cerr << path << ": error: " << e.what() << '\n';
            return 1;
        }
    }
    std::vector<AlignedClip> aligned;
    std::vector<const Clip*> pointers;
    QStringList names;
    for (const AlignmentInput& in : inputs) {
        aligned.push_back(in.aligned);
        pointers.push_back(in.opened.drawClip.get());
        names << QString::fromStdString(
            std::filesystem::path(in.opened.clip->path).filename().string());
    }
    AlignOptions alignOptions;
    alignOptions.mirror = mirror;
    const Alignment alignment = alignClips(aligned, alignOptions);
    const QString dir = QString::fromStdString(outDir);
    const QString path = QDir(dir).filePath(QStringLiteral("aligned.png"));
    try {
        if (!QDir(dir).exists() && !QDir().mkpath(dir))
            throw std::runtime_error("cannot create the folder");
        ui::ThumbnailRenderer renderer;
        ui::ThumbnailOptions options;
        options.size = QSize(width, height);
        const QImage page = ui::alignedSheet(renderer, pointers, names, alignment, options);
        // Written whole or not at all.
        QSaveFile file(path);
        if (!file.open(QIODevice::WriteOnly) || !page.save(&file, "PNG") || !file.commit())
            throw std::runtime_error(file.errorString().toStdString());
    } catch (const std::exception& e) {
        std::cerr << path.toStdString() << ": error: " << e.what() << '\n';
        return 1;
    }
    std::cout << path.toStdString() << '\n';
    return 0;
}

} // namespace keypose
