// keypose-cli: the command line, a thin shell over keypose_core (and keypose_render for thumbnails).
#include "app/analyze_command.h"
#include "app/compare_command.h"
#include "app/demo_command.h"
#include "app/eval_command.h"
#include "app/align_command.h"
#include "app/export_command.h"
#include "app/library_command.h"
#include "core/kinematics/joint_roles.h"
#include "core/formats/reader_registry.h"
#include "core/model/error.h"

#ifdef KEYPOSE_HAVE_THUMBNAILS
#include "app/thumbnails_command.h"
#endif
#ifdef KEYPOSE_HAVE_COMPARE_PLOT
#include "app/compare_plot.h"
#endif

#include <CLI/CLI.hpp>
#include <cstdio>

namespace {

// An existing clip file, or "file.glb#animation" / "file.fbx#take" whose file exists (glTF: one
// clip per animation, FBX: one per take).
const CLI::Validator kExistingClip(
    [](std::string& value) {
        return CLI::ExistingFile(keypose::splitClipReference(value).first);
    },
    "CLIP");

} // namespace

int main(int argc, char** argv)
{
    CLI::App app{"Keypose: adaptive keypose extraction from motion-capture clips"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "keypose-cli 0.1.0");

    keypose::cli::AnalyzeOptions analyze;
    std::vector<std::string> params;
    std::string mapFile;

    auto addCommon = [&](CLI::App* cmd) {
        cmd->add_option("--param", params,
                        "Method parameter NAME=VALUE (fc fmax fmin rf k leadin leadout height_norm fps map.ROLE)");
        cmd->add_option("--asf", analyze.load.asfPath, "Skeleton for .amc clips (default: <subject>.asf beside it)");
        cmd->add_option("--map", mapFile, "Joint-role mapping file: lines 'ROLE = JOINT'");
    };

    CLI::App* an = app.add_subcommand("analyze", "Find the keyposes of one or more clips");
    an->add_option("clips", analyze.clips, "BVH, AMC, C3D, glTF or FBX clips (file.glb#animation, file.fbx#take)")->required()->check(kExistingClip);
    an->add_option("--json", analyze.jsonPath, "Write the analysis as JSON to FILE ('-' = stdout)");
    an->add_option("--csv", analyze.csvPath, "Write the keyposes as CSV to FILE");
    an->add_flag("--full", analyze.full, "JSON also holds V and every scale's minima and u");
    an->add_option("--jobs,-j", analyze.jobs, "Clips analysed in parallel (default: one per core)")
        ->check(CLI::Range(1, 256));
    an->add_flag("!--no-progress", analyze.progress, "No progress bar");
    an->add_option("--mapping-store", analyze.mappingStore,
                   "Folder of remembered role mappings: a --map / map.ROLE mapping is remembered "
                   "for each clip's skeleton there, and clips given none get theirs");
    addCommon(an);

    // ---- the library (docs/library.md) ----
    keypose::cli::LibraryOptions lib;
    // The team library (docs/library.md "Team library (PostgreSQL)"): a libpq connection string
    // or service name; its password from ~/.pgpass or the service file, never from here.
    auto addServer = [&](CLI::App* cmd) {
        cmd->add_option("--server", lib.server,
               "PostgreSQL server of the library's user data: a libpq connection string or "
               "'service=NAME' (password from ~/.pgpass; the cache stays in --db)")
            ->envname("KEYPOSE_SERVER");
    };
    auto addDb = [&](CLI::App* cmd) {
        cmd->add_option("dir", lib.dir, "The library folder")
            ->required()
            ->check(CLI::ExistingDirectory);
        cmd->add_option("--db", lib.db, "Folder of library.db and cache.db (default: DIR/.keypose, "
                                        "or a per-user folder when DIR is read-only)");
        addServer(cmd);
    };
    CLI::App* ix =
        app.add_subcommand("index", "Index a folder of clips: analyse what is new or changed");
    addDb(ix);
    ix->add_option("--jobs,-j", lib.jobs, "Clips analysed in parallel (default: one per core)")
        ->check(CLI::Range(1, 256));
    ix->add_option("--param", lib.params, "Library parameter NAME=VALUE, stored for later runs");
    ix->add_flag("!--no-progress", lib.progress, "No progress bar");
    ix->add_flag("!--no-nice", lib.nice, "Workers at normal priority (default: nice +10)");
    ix->add_flag("--retry", lib.retry,
        "Analyse every failed clip again (else only those whose file changed)");
    bool followOn = false, followOff = false;
    ix->add_flag("--follow-links", followOn,
        "Index links to files outside the library (stored: later runs and commands too)");
    ix->add_flag(
          "--no-follow-links", followOff, "Skip links to outside the library again (the default)")
        ->excludes("--follow-links");
    CLI::App* ls =
        app.add_subcommand("list", "Every clip of a library with its keyposes and problems");
    addDb(ls);
    ls->add_option("--json", lib.json, "Write the list as JSON to FILE ('-' = stdout)");
    ls->add_option("--tag", lib.tagFilter, "Only clips with this tag (any case)");
    ls->add_option("--rating-min", lib.ratingMin, "Only clips rated at least N stars (0–5)");
    ls->add_option("--label", lib.labelFilter,
        "Only clips with this colour label (none, red, yellow, green, blue, purple)");
    CLI::App* tg = app.add_subcommand("tag", "Rate, label and tag library clips (stored in "
                                             "library.db); with no option, show them");
    addDb(tg);
    tg->add_option("clips", lib.clips, "The clips: paths in the library, or unique file names")
        ->required();
    tg->add_option("--add", lib.addTags, "Add this tag (repeatable; no commas or line breaks)")
        ->allow_extra_args(false);
    tg->add_option("--remove", lib.removeTags, "Remove this tag, in any case (repeatable)")
        ->allow_extra_args(false);
    tg->add_option("--rating", lib.rating, "Set the rating, 0–5 stars");
    tg->add_option("--label", lib.label,
        "Set the colour label: none, red, yellow, green, blue or purple");
    CLI::App* tr = app.add_subcommand("truth", "Show, import, export or remove a library clip's "
                                               "ground truth (stored in library.db)");
    tr->add_option("dir", lib.dir, "The library folder")->required()->check(CLI::ExistingDirectory);
    tr->add_option("clip", lib.clip, "The clip: its path in the library, or a unique file name")
        ->required();
    tr->add_option("--db", lib.db, "Folder of library.db and cache.db");
    addServer(tr);
    tr->add_option("--import", lib.importPath, "Store this <clip>.truth.json as the clip's truth")
        ->check(CLI::ExistingFile);
    tr->add_option("--export", lib.truthExportPath, "Write the stored truth to FILE ('-' = stdout)");
    tr->add_flag("--remove", lib.removeTruth, "Remove the stored truth");
    CLI::App* ed = app.add_subcommand("edit", "Add or remove keyposes of a library clip");
    addDb(ed);
    ed->add_option("clip", lib.clip, "The clip: its path in the library, or a unique file name");
    ed->add_option("--add", lib.add, "Frames to make keyposes")->expected(1, -1);
    ed->add_option("--remove", lib.remove, "Frames to make not keyposes")->expected(1, -1);
    ed->add_flag("--reset", lib.reset, "Drop every edit of the clip first");
    ed->add_option("--export", lib.exportPath,
                   "Write the clip's edits to a sidecar FILE ('-' = <clip>.keypose.json beside "
                   "it)");
    ed->add_option("--script", lib.script,
                   "Edits from FILE ('-' = stdin), lines 'CLIP +FRAME|-FRAME|reset' (CLIP may be "
                   "\"double quoted\" with \\\" and \\\\; '#' starts a comment), one "
                   "transaction each, 'ok N' printed when line N is stored");
    CLI::App* si =
        app.add_subcommand("similar", "Rank every keypose of a library by pose distance");
    addDb(si);
    si->add_option("query", lib.query, "CLIP:FRAME")->required();
    si->add_option("--top", lib.top, "How many matches")
        ->check(CLI::Range(1, 1000000))
        ->capture_default_str();
    si->add_flag("--mirror", lib.mirror, "Also match the left-right mirrored pose");
    si->add_flag("--exclude-clip", lib.excludeClip, "Leave out the query's own clip");
    si->add_flag("--best-per-clip", lib.bestPerClip,
                 "Only each clip's nearest keypose (one match per clip)");
    si->add_option("--json", lib.json, "Write the matches as JSON to FILE ('-' = stdout)");
    std::string serverUrl;
    CLI::App* sv = app.add_subcommand("server", "The team library on a PostgreSQL server");
    sv->require_subcommand(1);
    CLI::App* svInit = sv->add_subcommand("init", "Create (or migrate) the library's schema on "
                                                  "the server");
    svInit->add_option("url", serverUrl, "libpq connection string or 'service=NAME'")->required();
    CLI::App* fg =
        app.add_subcommand("forget", "Drop missing clips and their edits from a library");
    addDb(fg);
    fg->add_option("clips", lib.clips, "Missing clips to drop");
    fg->add_flag("--all-missing", lib.allMissing, "Drop every missing clip");

    // ---- evaluation against ground truth (docs/formats.md "Ground truth", "Evaluation") ----
    keypose::cli::EvalOptions evalOpts;
    CLI::App* ev = app.add_subcommand("eval", "Score each clip's keyposes against its ground truth "
                                              "(precision, recall, F as in the paper's section 4.4)");
    ev->add_option("clips", evalOpts.clips, "BVH, AMC, C3D, glTF or FBX clips (file.glb#animation, file.fbx#take)")->required()->check(kExistingClip);
    ev->add_option("--truth", evalOpts.truthDir,
                   "Folder of <clip>.truth.json files (default: beside each clip)")
        ->check(CLI::ExistingDirectory);
    ev->add_option("--library", evalOpts.libraryDir,
                   "An indexed library: its clips' ground truth from its library.db (else the files)")
        ->check(CLI::ExistingDirectory);
    ev->add_option("--db", evalOpts.dbDir, "With --library: folder of its library.db");
    ev->add_option("--json", evalOpts.jsonPath, "Write the scores as JSON to FILE ('-' = stdout)");
    std::string methodNames;
    for (const keypose::KeyposeMethod& m : keypose::keyposeMethods())
        methodNames += (methodNames.empty() ? "" : ", ") + m.name;
    ev->add_option("--method", evalOpts.method, "Keyposes by: " + methodNames
                                                + " (default: adaptive, the paper's)")
        ->capture_default_str();
    std::string presetNames;
    for (const keypose::Preset& p : keypose::presets())
        presetNames += (presetNames.empty() ? "" : ", ") + p.category;
    ev->add_option("--preset", evalOpts.preset,
                   "The method's settings for a motion category (paper Table 4): " + presetNames
                       + ", or auto (the category of each clip's ground truth); default: the "
                         "method's defaults. --set overrides it");
    ev->add_flag("--reconstruction", evalOpts.reconstruction,
        "Also the reconstruction error: the clip rebuilt from its keyposes (slerp) and from "
        "uniform sampling with as many; mean / max / velocity, body heights");
    std::vector<std::string> evalSets;
    ev->add_option("--set", evalSets, "A parameter of --method, NAME=VALUE (e.g. de=2.8); "
                                      "docs/method.md lists them");
    double evalDe = -1;
    ev->add_option("--de", evalDe, "Shorthand for --set de=D_E (curve simplification)")
        ->check(CLI::NonNegativeNumber);
    ev->final_callback([&] {
        for (const std::string& kv : evalSets) {
            const auto eq = kv.find('=');
            if (eq == std::string::npos || eq == 0)
                throw CLI::ValidationError("--set", "expected NAME=VALUE, got '" + kv + "'");
            try {
                std::size_t used = 0;
                const double v = std::stod(kv.substr(eq + 1), &used);
                if (used != kv.size() - eq - 1)
                    throw std::invalid_argument(kv);
                evalOpts.settings[kv.substr(0, eq)] = v;
            } catch (const std::exception&) {
                throw CLI::ValidationError("--set", "'" + kv + "': the value is not a number");
            }
        }
        if (evalDe >= 0)
            evalOpts.settings["de"] = evalDe;
    });
    addCommon(ev);

    // ---- the comparison (docs/formats.md "Evaluation"; the paper's Fig. 9) ----
    keypose::cli::CompareOptions cmpOpts;
    CLI::App* cm = app.add_subcommand("compare", "Every keypose method, each with its preset, "
                                                 "scored on each clip: the paper's Fig. 9 as a table");
    cm->add_option("clips", cmpOpts.clips, "BVH, AMC, C3D, glTF or FBX clips (file.glb#animation, file.fbx#take)")->required()->check(kExistingClip);
    cm->add_option("--truth", cmpOpts.truthDir,
                   "Folder of <clip>.truth.json files and paper_counts.json (default: beside each clip)")
        ->check(CLI::ExistingDirectory);
    cm->add_option("--library", cmpOpts.libraryDir,
                   "An indexed library: its clips' ground truth from its library.db (else the files)")
        ->check(CLI::ExistingDirectory);
    cm->add_option("--db", cmpOpts.dbDir, "With --library: folder of its library.db");
    cm->add_option("--json", cmpOpts.jsonPath, "Write the results as JSON to FILE ('-' = stdout)");
    cm->add_option("--plot", cmpOpts.plotPath, "Write a grouped bar chart of the category means (PNG)");
    std::string plotSize = "900x500";
    cm->add_option("--plot-size", plotSize, "Size of the --plot image, WxH")->capture_default_str();
    cm->add_flag("--pr", cmpOpts.pr, "Cells P/R/F instead of F");
    cm->add_option("--preset", cmpOpts.preset,
                   "auto (each clip's truth category), a category (" + presetNames
                       + "), or none (every method's defaults)")
        ->capture_default_str();
    addCommon(cm);

    // ---- the generated demo library (core/demo) ----
    std::string demoDir;
    bool demoIfStale = false;
    CLI::App* dl = app.add_subcommand("demo-library", "Write the generated demo library: ~24 "
                                                      "clips with their exact ground truth");
    dl->add_option("out", demoDir, "Output folder (created)")->required();
    dl->add_flag("--if-stale", demoIfStale,
                 "Only when OUT is not a demo library of this generator version");

    // ---- clips out as BVH (core/io/clip_export; docs/formats.md "Export") ----
    keypose::cli::ExportOptions exportOpts;
    CLI::App* ex = app.add_subcommand("export", "Write a clip as BVH, trimmed to a range, or as "
                                                "its keyposes alone (a blocking pass)");
    ex->add_option("clip", exportOpts.clip, "BVH, AMC or glTF clip (file.glb#animation)")
        ->required()
        ->check(kExistingClip);
    ex->add_option("--bvh", exportOpts.bvhPath, "Output BVH file (written atomically)")->required();
    ex->add_option("--range", exportOpts.range,
        "Frames FIRST:LAST, 0-based as `analyze` prints them, both included (either may be empty)");
    CLI::Option* exKeyframes = ex->add_flag("--keyframes", exportOpts.keyframes,
        "The clip rebuilt from its keyposes (edits in <clip>.keypose.json applied): rotations "
        "by slerp, positions linearly");
    ex->add_flag("--hold", exportOpts.hold, "With --keyframes: each keypose held until the next")
        ->needs(exKeyframes);
    addCommon(ex);

    // ---- clips aligned on their keyposes (core/keypose/alignment; docs/method.md) ----
    keypose::cli::AlignCommandOptions alignOpts;
    CLI::App* al = app.add_subcommand("align", "Match the keyposes of two or more clips by pose "
                                                "(the first clip's time is the common time)");
    al->add_option("clips", alignOpts.clips, "Two to four clips (file.glb#animation, file.fbx#take)")
        ->required()
        ->expected(2, 16)
        ->check(kExistingClip);
    al->add_flag("--mirror", alignOpts.mirror,
        "A clip may match as its mirror (left and right swapped) when that fits better");
    al->add_option("--json", alignOpts.jsonPath, "Write the alignment as JSON to FILE ('-' = stdout)");
    addCommon(al);

#ifdef KEYPOSE_HAVE_THUMBNAILS
    std::string thumbClip, outDir, size = "320x320";
    bool sheet = false;
    CLI::App* th = app.add_subcommand("thumbnails", "Render the keyposes of a clip as PNG images");
    std::string thumbLibrary, thumbDb;
    th->add_option("clip", thumbClip, "BVH, AMC or glTF clip")->check(kExistingClip);
    std::vector<std::string> thumbAlign;
    bool thumbMirror = false;
    th->add_option("--align", thumbAlign,
           "Two to four clips aligned on their keyposes: OUT/aligned.png, a row per clip and a "
           "column per matched keypose (as `align` matches them)")
        ->expected(2, 4)
        ->check(kExistingClip);
    th->add_flag("--mirror", thumbMirror, "With --align: a clip may match as its mirror");
    th->add_option("--library", thumbLibrary,
                   "An indexed library: a folder per clip in OUT, keyposes after edits")
        ->check(CLI::ExistingDirectory);
    th->add_option("--db", thumbDb, "With --library: folder of its library.db and cache.db");
    th->add_option("--out", outDir, "Output folder")->required();
    th->add_option("--size", size, "Image size WxH")->capture_default_str();
    th->add_flag("--sheet", sheet, "Also write DIR/sheet.png, a contact sheet of all keyposes");
    addCommon(th);
#endif

    CLI11_PARSE(app, argc, argv);

    try {
        for (const std::string& p : params) {
            const auto eq = p.find('=');
            if (eq == std::string::npos || eq == 0)
                throw keypose::AnalysisError("--param expects NAME=VALUE, got '" + p + "'");
            analyze.params.set(p.substr(0, eq), p.substr(eq + 1));
        }
        if (!mapFile.empty())
            for (const auto& [role, joint] : keypose::loadRoleMapping(mapFile))
                analyze.params.roleMap[role] = joint;
        if (analyze.params.fps > 0)
            analyze.load.fps = analyze.params.fps;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keypose-cli: error: %s\n", e.what());
        return 2;
    }

    if (dl->parsed())
        return keypose::cli::runDemoLibrary(demoDir, demoIfStale);
    if (ev->parsed()) {
        evalOpts.load = analyze.load;
        evalOpts.params = analyze.params;
        return keypose::cli::runEval(evalOpts);
    }
    if (cm->parsed()) {
        if (std::sscanf(plotSize.c_str(), "%dx%d", &cmpOpts.plotWidth, &cmpOpts.plotHeight) != 2
            || cmpOpts.plotWidth < 100 || cmpOpts.plotHeight < 100 || cmpOpts.plotWidth > 8192
            || cmpOpts.plotHeight > 8192) {
            std::fprintf(stderr, "keypose-cli: error: --plot-size expects WxH between 100 and "
                                 "8192, got '%s'\n", plotSize.c_str());
            return 2;
        }
        if (cmpOpts.preset == "none")
            cmpOpts.preset.clear();
        cmpOpts.load = analyze.load;
        cmpOpts.params = analyze.params;
#ifdef KEYPOSE_HAVE_COMPARE_PLOT
        cmpOpts.plot = keypose::cli::saveComparePlot;
#endif
        return keypose::cli::runCompare(cmpOpts);
    }
    if (an->parsed())
        return keypose::cli::runAnalyze(analyze);
    if (al->parsed()) {
        alignOpts.load = analyze.load;
        alignOpts.params = analyze.params;
        return keypose::cli::runAlign(alignOpts);
    }
    if (ex->parsed()) {
        exportOpts.load = analyze.load;
        exportOpts.params = analyze.params;
        return keypose::cli::runExport(exportOpts);
    }
    if (svInit->parsed())
        return keypose::cli::runServerInit(serverUrl);
    if (ix->parsed()) {
        if (followOn || followOff)
            lib.followLinks = followOn ? 1 : 0;
        return keypose::cli::runIndex(lib);
    }
    if (ls->parsed())
        return keypose::cli::runList(lib);
    if (tr->parsed())
        return keypose::cli::runTruth(lib);
    if (ed->parsed()) {
        if (lib.clip.empty() == lib.script.empty()) {
            std::fprintf(stderr, "keypose-cli: error: edit needs CLIP or --script, not both\n");
            return 2;
        }
        return keypose::cli::runEdit(lib);
    }
    if (si->parsed())
        return keypose::cli::runSimilar(lib);
    if (fg->parsed())
        return keypose::cli::runForget(lib);
    if (tg->parsed()) {
        lib.setRating = tg->get_option("--rating")->count() > 0;
        return keypose::cli::runTag(lib);
    }
#ifdef KEYPOSE_HAVE_THUMBNAILS
    if (th->parsed()) {
        int w = 0, h = 0;
        if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16 || w > 8192 || h > 8192) {
            std::fprintf(stderr, "keypose-cli: error: --size expects WxH between 16 and 8192, got '%s'\n",
                         size.c_str());
            return 2;
        }
        if (int(!thumbClip.empty()) + int(!thumbLibrary.empty()) + int(!thumbAlign.empty()) != 1) {
            std::fprintf(stderr,
                "keypose-cli: error: thumbnails needs one of a CLIP, --library DIR or --align A B\n");
            return 2;
        }
        if (!thumbAlign.empty())
            return keypose::runAlignedThumbnailsCommand(
                thumbAlign, outDir, w, h, thumbMirror, analyze.load, analyze.params);
        if (!thumbLibrary.empty())
            return keypose::runLibraryThumbnailsCommand(thumbLibrary, thumbDb, outDir, w, h, sheet);
        return runThumbnailsCommand(thumbClip, outDir, w, h, sheet, analyze.load, analyze.params);
    }
#endif
    return 0;
}
