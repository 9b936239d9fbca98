#include "app/library_command.h"

#include "core/keypose/edit_script.h"
#include "core/library/library.h"
#include "core/model/error.h"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace keypose::cli {
namespace {

using library::ClipRow;
using library::Library;

std::atomic<bool> g_cancel { false };

void onInterrupt(int)
{
    g_cancel = true;
}

// Finds a clip by relative path, by a path to the file, or by a file name that is unique.
ClipRow resolveClip(const Library& lib, const std::string& text)
{
    if (auto row = lib.clipByPath(text))
        return *row;
    std::error_code ec;
    if (fs::exists(text, ec)) {
        const fs::path rel
            = fs::relative(fs::weakly_canonical(fs::absolute(text), ec), lib.location().root, ec);
        if (auto row = lib.clipByPath(rel.generic_string()))
            return *row;
    }
    std::vector<ClipRow> named;
    for (const ClipRow& r : lib.clips())
        if (fs::path(r.relPath).filename() == text)
            named.push_back(r);
    if (named.size() == 1)
        return named.front();
    if (named.empty())
        throw library::LibraryError(text
            + ": error: no such clip in the library (run 'keypose-cli "
              "index' first?)");
    throw library::LibraryError(text + ": error: several clips have that name (" + named[0].relPath
        + ", " + named[1].relPath + ", …): give the path relative to the library");
}

std::string timeText(double seconds)
{
    if (seconds < 0)
        return "--:--";
    const int s = static_cast<int>(seconds + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%d:%02d", s / 60, s % 60);
    return buf;
}

// Writes to FILE or stdout ("-"); false on an I/O error.
bool writeOutput(const std::string& path, const std::string& text)
{
    if (path == "-") {
        std::cout << text;
        std::cout.flush();
        return static_cast<bool>(std::cout);
    }
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    return static_cast<bool>(f);
}

nlohmann::json clipJson(const ClipRow& r, const KeyposeEdits& edits)
{
    nlohmann::json added = nlohmann::json::array(), removed = nlohmann::json::array();
    for (const auto& [frame, on] : edits.overrides)
        (on ? added : removed).push_back(frame);
    return { { "id", r.id }, { "path", r.relPath }, { "format", r.format }, { "size", r.size },
        { "mtime_ns", r.mtimeNs }, { "frames", r.frames }, { "fps", r.fps },
        { "duration", r.duration }, { "joints", r.joints }, { "layout", r.layout },
        { "analysed", r.analysed }, { "keyposes", r.keyposes },
        { "automatic_keyposes", r.automaticKeyposes }, { "edited", r.edited },
        { "edits", { { "added", added }, { "removed", removed } } }, { "missing", r.missing },
        { "problem", r.problem }, { "note", r.note } };
}

template <class F> int guarded(F&& body)
{
    try {
        return body();
    } catch (const library::LibraryError& e) {
        std::fprintf(stderr, "keypose-cli: %s\n", e.what());
        return 2;
    } catch (const ParseError& e) {  // what() is "file:line:column: error: …" already
        std::fprintf(stderr, "keypose-cli: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keypose-cli: error: %s\n", e.what());
        return 2;
    }
}

// Applies one edit to the stored overrides: an override equal to the automatic state is dropped.
void applyEdit(KeyposeEdits& edits, const ClipRow& row, int frame, bool on)
{
    if (frame < 0 || (row.analysed && row.frames > 0 && frame >= row.frames))
        throw library::LibraryError(row.relPath + ": error: frame " + std::to_string(frame)
            + " is outside the clip (0–" + std::to_string(row.frames - 1) + ")");
    if (!row.analysed) {
        edits.overrides[frame] = on;
        return;
    }
    setKeypose(edits, row.automatic, frame, on);
}

} // namespace

int runIndex(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db);
        if (!o.params.empty()) {
            Params p = lib->libraryParams();
            for (const std::string& nv : o.params) {
                const auto eq = nv.find('=');
                if (eq == std::string::npos || eq == 0)
                    throw AnalysisError("--param expects NAME=VALUE, got '" + nv + "'");
                p.set(nv.substr(0, eq), nv.substr(eq + 1));
            }
            lib->setLibraryParams(p);
        }
        std::signal(SIGINT, onInterrupt);
        std::signal(SIGTERM, onInterrupt);
        library::IndexOptions options;
        options.jobs = o.jobs;
        options.lowPriority = o.nice;
        options.cancel = &g_cancel;
        const bool bar = o.progress && isatty(2);
        std::mutex barMutex;
        if (bar)
            options.progress = [&](const library::IndexProgress& p) {
                std::lock_guard lock(barMutex);
                constexpr int kWidth = 30;
                const int filled = p.total ? p.done * kWidth / p.total : kWidth;
                std::fprintf(stderr, "\r[%.*s%*s] %d/%d %-28.28s %s left", filled,
                    "##############################", kWidth - filled, "", p.done, p.total,
                    p.current.c_str(), timeText(p.secondsLeft).c_str());
                std::fflush(stderr);
            };
        const auto t0 = std::chrono::steady_clock::now();
        const library::IndexSummary s = lib->index(options);
        const double seconds
            = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (bar)
            std::fprintf(stderr, "\r%*s\r", 90, "");
        const auto& loc = lib->location();
        std::printf("%s: %d new, %d changed, %d unchanged, %d moved, %d missing, %d failed; "
                    "%d analysed in %.2f s%s\n",
            loc.root.c_str(), s.added, s.changed, s.unchanged, s.moved, s.missing, s.failed,
            s.analysed, seconds, s.cancelled ? " (cancelled: run again to resume)" : "");
        if (loc.fallback)
            std::printf("the folder is not writable: the index is in %s\n", loc.dbDir.c_str());
        for (const auto& [path, error] : s.failures)
            std::printf("failed: %s\n", error.c_str());
        return s.cancelled ? 130 : 0;
    });
}

int runList(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db);
        const std::vector<ClipRow> rows = lib->clips();
        if (!o.json.empty()) {
            nlohmann::json clips = nlohmann::json::array();
            for (const ClipRow& r : rows)
                clips.push_back(clipJson(r, lib->edits(r.id)));
            const nlohmann::json doc = { { "format", "keypose-library" }, { "version", 1 },
                { "root", lib->location().root }, { "db", lib->location().dbDir },
                { "clips", clips } };
            if (!writeOutput(o.json, doc.dump(2) + "\n")) {
                std::fprintf(stderr, "%s: error: cannot write the JSON output\n", o.json.c_str());
                return 1;
            }
            if (o.json == "-")
                return 0;
        }
        for (const ClipRow& r : rows) {
            std::string state = r.missing ? " missing" : r.problem.empty() ? "" : " failed";
            if (r.edited)
                state += " edited";
            std::printf("%s\t%s\t%d frames\t%.4g fps\t%.2f s\t%zu keyposes:", r.relPath.c_str(),
                r.format.c_str(), r.frames, r.fps, r.duration, r.keyposes.size());
            for (int f : r.keyposes)
                std::printf(" %d", f);
            std::printf("%s\n", state.c_str());
            if (!r.problem.empty())
                std::printf("\t%s\n", r.problem.c_str());
        }
        return 0;
    });
}

int runEdit(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db);
        if (!o.script.empty()) {
            // One transaction per line; "ok N" is printed once line N is committed.
            // Grammar (quoting, comments): core/keypose/edit_script.h. A bad line stops the
            // script with its ParseError; the lines before it stay stored.
            std::ifstream file;
            if (o.script != "-") {
                file.open(o.script, std::ios::binary);
                if (!file)
                    throw library::LibraryError(o.script + ": error: cannot read the edit script");
            }
            std::istream& in = o.script == "-" ? std::cin : file;
            const std::string scriptName = o.script == "-" ? "<stdin>" : o.script;
            std::string line;
            for (int n = 1; std::getline(in, line); ++n) {
                const std::optional<EditCommand> cmd = parseEditScriptLine(line, scriptName, n);
                if (!cmd)
                    continue;
                const ClipRow row = resolveClip(*lib, cmd->clip);
                KeyposeEdits e = lib->edits(row.id);
                if (cmd->op == EditCommand::Op::Reset)
                    e = {};
                else
                    applyEdit(e, row, cmd->frame, cmd->op == EditCommand::Op::Add);
                lib->setEdits(row.id, e);
                std::printf("ok %d\n", n);
                std::fflush(stdout);
            }
            return 0;
        }
        const ClipRow row = resolveClip(*lib, o.clip);
        KeyposeEdits e = o.reset ? KeyposeEdits {} : lib->edits(row.id);
        for (int f : o.add)
            applyEdit(e, row, f, true);
        for (int f : o.remove)
            applyEdit(e, row, f, false);
        if (o.reset || !o.add.empty() || !o.remove.empty())
            lib->setEdits(row.id, e);
        if (!o.exportPath.empty())
            lib->exportEdits(row.id, o.exportPath == "-" ? std::string() : o.exportPath);
        const ClipRow now = *lib->clip(row.id);
        std::printf("%s: %zu keyposes:", now.relPath.c_str(), now.keyposes.size());
        for (int f : now.keyposes)
            std::printf(" %d", f);
        std::printf("%s\n", now.analysed ? "" : " (not analysed yet)");
        return 0;
    });
}

int runSimilar(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db);
        const auto colon = o.query.rfind(':');
        if (colon == std::string::npos || colon == 0 || colon + 1 == o.query.size())
            throw library::LibraryError(o.query + ": error: expected CLIP:FRAME");
        const ClipRow row = resolveClip(*lib, o.query.substr(0, colon));
        int frame = 0;
        try {
            size_t used = 0;
            frame = std::stoi(o.query.substr(colon + 1), &used);
            if (used != o.query.size() - colon - 1)
                throw std::invalid_argument("trailing text");
        } catch (const std::exception&) {
            throw library::LibraryError(o.query + ": error: the frame must be a whole number");
        }
        const auto matches = lib->similar(row.id, frame, o.top, o.mirror);
        std::map<std::int64_t, std::string> paths;
        for (const ClipRow& r : lib->clips())
            paths[r.id] = r.relPath;
        if (!o.json.empty()) {
            nlohmann::json out = nlohmann::json::array();
            for (const auto& m : matches)
                out.push_back({ { "clip", paths[m.clip] }, { "id", m.clip }, { "frame", m.frame },
                    { "distance", m.distance }, { "mirrored", m.mirrored } });
            const nlohmann::json doc
                = { { "query", { { "clip", row.relPath }, { "frame", frame } } },
                      { "mirror", o.mirror }, { "matches", out } };
            if (!writeOutput(o.json, doc.dump(2) + "\n"))
                return 1;
            if (o.json == "-")
                return 0;
        }
        int rank = 0;
        for (const auto& m : matches)
            std::printf("%3d  %.4f  %s:%d%s\n", ++rank, m.distance, paths[m.clip].c_str(), m.frame,
                m.mirrored ? "  (mirrored)" : "");
        return 0;
    });
}

int runForget(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db);
        std::vector<ClipRow> targets;
        if (o.allMissing) {
            for (const ClipRow& r : lib->clips())
                if (r.missing)
                    targets.push_back(r);
        }
        for (const std::string& c : o.clips)
            targets.push_back(resolveClip(*lib, c));
        int refused = 0;
        for (const ClipRow& r : targets) {
            if (lib->forget(r.id)) {
                std::printf("forgot %s\n", r.relPath.c_str());
            } else {
                std::fprintf(stderr,
                    "%s: error: the file is still there; only missing clips "
                    "are forgotten\n",
                    r.relPath.c_str());
                ++refused;
            }
        }
        return refused ? 1 : 0;
    });
}

int runTruth(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db);
        const ClipRow row = resolveClip(*lib, o.clip);
        if (!o.importPath.empty()) {
            GroundTruth t = loadTruth(o.importPath); // file:line:column on a malformed file
            const std::string name = fs::path(row.relPath).filename().string();
            if (!t.clip.empty() && t.clip != name)
                std::fprintf(stderr, "%s: warning: the ground truth names clip '%s', not '%s'\n",
                             o.importPath.c_str(), t.clip.c_str(), name.c_str());
            t.clip = name;
            lib->setTruth(row.id, t);
        }
        if (o.removeTruth)
            lib->setTruth(row.id, std::nullopt);
        const std::optional<GroundTruth> t = lib->truth(row.id);
        if (!o.truthExportPath.empty() && o.truthExportPath != "-") {
            if (!t)
                throw library::LibraryError(row.relPath + ": error: no ground truth stored");
            saveTruth(o.truthExportPath, *t);
        } else if (o.truthExportPath == "-" || (o.importPath.empty() && !o.removeTruth)) {
            if (!t)
                throw library::LibraryError(row.relPath + ": error: no ground truth stored");
            std::fputs(truthToJsonText(*t).c_str(), stdout);
        }
        return 0;
    });
}

TruthFinder::TruthFinder(std::string truthDir, const std::string& libraryDir,
                         const std::string& dbDir)
    : m_truthDir(std::move(truthDir))
{
    if (libraryDir.empty())
        return;
    const library::Location loc = library::locate(libraryDir, dbDir);
    if (!fs::exists(fs::path(loc.dbDir) / "library.db"))
        throw library::LibraryError(libraryDir + ": error: not an indexed library (no library.db in "
                                    + loc.dbDir + "; run 'keypose-cli index " + libraryDir + "')");
    m_library = Library::open(libraryDir, dbDir);
}

TruthFinder::~TruthFinder() = default;

std::unique_ptr<TruthFinder> TruthFinder::open(std::string truthDir, const std::string& libraryDir,
                                               const std::string& dbDir)
{
    try {
        return std::make_unique<TruthFinder>(std::move(truthDir), libraryDir, dbDir);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keypose-cli: %s\n", e.what());
        return nullptr;
    }
}

std::optional<GroundTruth> TruthFinder::find(const std::string& clipPath, std::string& where) const
{
    if (m_library) {
        std::error_code ec;
        const fs::path rel = fs::relative(fs::weakly_canonical(fs::absolute(clipPath), ec),
                                          m_library->location().root, ec);
        if (!ec && !rel.empty() && *rel.begin() != "..")
            if (auto row = m_library->clipByPath(rel.generic_string()))
                if (auto t = m_library->truth(row->id)) {
                    where = m_library->location().dbDir + "/library.db (" + row->relPath + ")";
                    return t;
                }
    }
    where = truthPathFor(clipPath, m_truthDir);
    if (!fs::exists(where))
        return std::nullopt;
    return loadTruth(where);
}

} // namespace keypose::cli
