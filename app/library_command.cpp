#include "app/library_command.h"

#include "app/escape_text.h"
#include "app/stop_signal.h"
#include "core/keypose/edit_script.h"
#include "core/library/library.h"
#include "core/library/pg_store.h"
#include "core/model/error.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace keypose::cli {
namespace {

using library::ClipRow;
using library::Library;

// Finds a clip by relative path, by a path to the file, or by a file name that is unique.
// `rows` (optional): the library's rows read once, for commands that name many clips.
ClipRow resolveClip(const Library& lib, const std::string& text,
                    const std::vector<ClipRow>* rows = nullptr)
{
    if (rows) {
        for (const ClipRow& r : *rows)
            if (r.relPath == text)
                return r;
    } else if (auto row = lib.files().clipByPath(text)) {
        return *row;
    }
    std::error_code ec;
    if (fs::exists(text, ec)) {
        const fs::path rel
            = fs::relative(fs::weakly_canonical(fs::absolute(text), ec), lib.location().root, ec);
        if (auto row = lib.files().clipByPath(rel.generic_string()))
            return *row;
    }
    std::vector<ClipRow> named;
    for (const ClipRow& r : rows ? *rows : lib.clips())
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

// Writes to FILE or stdout ("-"); false on an I/O error after printing
// "FILE: error: cannot write the JSON output: REASON" (a full disk names the file).
bool writeOutput(const std::string& path, const std::string& text)
{
    errno = 0;
    bool ok;
    if (path == "-") {
        std::cout << text;
        std::cout.flush();
        ok = static_cast<bool>(std::cout);
    } else {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f << text;
        f.flush();
        ok = static_cast<bool>(f);
        f.close();
        ok = ok && !f.fail();
    }
    if (!ok)
        std::fprintf(stderr, "%s: error: cannot write the JSON output: %s\n",
            path == "-" ? "standard output" : path.c_str(), std::strerror(errno ? errno : EIO));
    return ok;
}

// JSON text of any path: bytes that are not UTF-8 become U+FFFD (the raw bytes go to a
// "path_bytes" field, docs/formats.md), so one odd name never fails the whole document.
std::string dumpJson(const nlohmann::json& doc)
{
    return doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

bool validUtf8(const std::string& text)
{
    try {
        (void)nlohmann::json(text).dump();
        return true;
    } catch (const nlohmann::json::type_error&) {
        return false;
    }
}

std::string hexBytes(const std::string& text)
{
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned char c : text) {
        out += digits[c >> 4];
        out += digits[c & 15];
    }
    return out;
}

// {"path": …} plus, for a name that is not UTF-8, "path_bytes": its bytes in hex.
void addPath(nlohmann::json& object, const char* key, const std::string& path)
{
    object[key] = path;
    if (!validUtf8(path))
        object[std::string(key) + "_bytes"] = hexBytes(path);
}

nlohmann::json clipJson(const ClipRow& r, const KeyposeEdits& edits)
{
    nlohmann::json added = nlohmann::json::array(), removed = nlohmann::json::array();
    for (const auto& [frame, on] : edits.overrides)
        (on ? added : removed).push_back(frame);
    nlohmann::json j = { { "id", r.id }, { "path", r.relPath }, { "format", r.format },
        { "size", r.size }, { "mtime_ns", r.mtimeNs }, { "frames", r.frames }, { "fps", r.fps },
        { "duration", r.duration }, { "joints", r.joints }, { "layout", r.layout },
        { "analysed", r.analysed }, { "keyposes", r.keyposes },
        { "automatic_keyposes", r.automaticKeyposes }, { "edited", r.edited },
        { "edits", { { "added", added }, { "removed", removed } } }, { "missing", r.missing },
        { "problem", r.problem }, { "note", r.note }, { "rating", r.rating },
        { "label", library::labelName(r.label) }, { "tags", r.tags },
        { "has_truth", r.hasTruth } };
    addPath(j, "path", r.relPath);
    return j;
}

// A label name of the command line, or LibraryError naming the choices.
library::ColourLabel labelOption(const std::string& option, const std::string& name)
{
    if (const auto label = library::parseLabel(name))
        return *label;
    std::string names;
    for (const std::string& n : library::labelNames())
        names += (names.empty() ? "" : ", ") + n;
    throw library::LibraryError(option + " '" + escapeText(name.substr(0, 40))
        + "': error: expected a colour label: " + names);
}

// `list --tag/--rating-min/--label`: the clips that pass every filter given.
bool passesFilters(
    const ClipRow& r, const LibraryOptions& o, std::optional<library::ColourLabel> label)
{
    if (r.rating < o.ratingMin)
        return false;
    if (label && r.label != *label)
        return false;
    if (!o.tagFilter.empty()
        && std::none_of(r.tags.begin(), r.tags.end(),
            [&](const std::string& t) { return library::sameTag(t, o.tagFilter); }))
        return false;
    return true;
}

// "★★★☆☆ red  tags: a, b" as the text list and `tag` print them.
std::string curationText(const ClipRow& r)
{
    std::string stars;
    for (int i = 0; i < library::kMaxRating; ++i)
        stars += i < r.rating ? "★" : "☆";
    std::string text = stars + " " + library::labelName(r.label) + "\ttags:";
    for (size_t i = 0; i < r.tags.size(); ++i)
        text += (i ? ", " : " ") + escapeText(r.tags[i]);
    return text;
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

// For `edit --add F` / `--remove F` on an analysed clip: the note to print when F already is
// (or already is not) a keypose after the clip's edits, so the edit stores nothing; else empty.
std::string unchangedEditNote(const ClipRow& row, const KeyposeEdits& edits, int frame, bool on)
{
    if (!row.analysed)
        return {};
    const std::vector<int> now = applyEdits(row.automatic, edits);
    if (std::binary_search(now.begin(), now.end(), frame) != on)
        return {};
    return escapeText(row.relPath) + ": frame " + std::to_string(frame)
        + (on ? " is already a keypose; nothing stored" : " is not a keypose; nothing stored");
}

// The notes of `edit --add/--remove` for frames already in the state asked (`current`: the
// clip's edits before this command, after --reset), on stdout.
void printUnchangedEdits(const ClipRow& row, const KeyposeEdits& current, const LibraryOptions& o)
{
    for (int f : o.add)
        if (const std::string note = unchangedEditNote(row, current, f, true); !note.empty())
            std::printf("%s\n", note.c_str());
    for (int f : o.remove)
        if (const std::string note = unchangedEditNote(row, current, f, false); !note.empty())
            std::printf("%s\n", note.c_str());
}

// The override one edit stores for `frame`: nullopt when `on` is the automatic state (the
// override is dropped), else `on`. Stored as that frame's row alone, never the clip's whole set.
std::optional<bool> overrideFor(const ClipRow& row, int frame, bool on)
{
    if (frame < 0 || (row.analysed && row.frames > 0 && frame >= row.frames))
        throw library::LibraryError(row.relPath + ": error: frame " + std::to_string(frame)
            + " is outside the clip (0–" + std::to_string(row.frames - 1) + ")");
    if (!row.analysed)
        return on;
    const bool automatic
        = std::find(row.automatic.begin(), row.automatic.end(), frame) != row.automatic.end();
    return on == automatic ? std::nullopt : std::optional<bool>(on);
}

} // namespace

int runServerInit(const std::string& url)
{
    return guarded([&] {
        std::printf("%s\n", library::PgStore::initServer(url).c_str());
        return 0;
    });
}

int runIndex(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db, o.server);
        // One row per NAME=VALUE, checked together: another process's change of another
        // parameter is kept.
        std::vector<std::pair<std::string, std::string>> changes;
        for (const std::string& nv : o.params) {
            const auto eq = nv.find('=');
            if (eq == std::string::npos || eq == 0)
                throw AnalysisError("--param expects NAME=VALUE, got '" + nv + "'");
            changes.emplace_back(nv.substr(0, eq), nv.substr(eq + 1));
        }
        if (!changes.empty())
            lib->settings().changeLibraryParams(changes);
        if (o.followLinks >= 0)
            lib->settings().setFollowLinks(o.followLinks == 1);
        installStopHandlers();
        library::IndexOptions options;
        options.jobs = o.jobs;
        options.lowPriority = o.nice;
        options.cancel = &g_stopRequested;
        options.retry = o.retry;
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
            escapeText(loc.root).c_str(), s.added, s.changed, s.unchanged, s.moved, s.missing,
            s.failed, s.analysed, seconds, s.cancelled ? " (cancelled: run again to resume)" : "");
        if (loc.fallback)
            std::printf("the folder is not writable: the index is in %s\n", loc.dbDir.c_str());
        for (const auto& [path, error] : s.failures)
            std::printf("failed: %s\n", escapeText(error).c_str());
        for (const auto& [path, why] : s.skipped)
            std::printf("skipped: %s: %s\n", escapeText(path).c_str(), why.c_str());
        return s.cancelled || stopRequested() ? stopExitCode() : 0;
    });
}

int runList(const LibraryOptions& o)
{
    return guarded([&] {
        if (o.ratingMin < 0 || o.ratingMin > library::kMaxRating)
            throw library::LibraryError("--rating-min " + std::to_string(o.ratingMin)
                + ": error: a rating is 0 to " + std::to_string(library::kMaxRating) + " stars");
        std::optional<library::ColourLabel> label;
        if (!o.labelFilter.empty())
            label = labelOption("--label", o.labelFilter);
        const std::string tag = o.tagFilter.empty() ? "" : library::normaliseTag(o.tagFilter);
        LibraryOptions filters = o;
        filters.tagFilter = tag;
        auto lib = Library::open(o.dir, o.db, o.server);
        std::vector<ClipRow> rows = lib->clips();
        std::erase_if(rows, [&](const ClipRow& r) { return !passesFilters(r, filters, label); });
        if (!o.json.empty()) {
            nlohmann::json clips = nlohmann::json::array();
            for (const ClipRow& r : rows)
                clips.push_back(clipJson(r, lib->edits(r.id)));
            nlohmann::json doc = { { "format", "keypose-library" }, { "version", 1 } };
            addPath(doc, "root", lib->location().root);
            addPath(doc, "db", lib->location().dbDir);
            doc["clips"] = clips;
            if (!writeOutput(o.json, dumpJson(doc)))
                return 1;
            if (o.json == "-")
                return 0;
        }
        for (const ClipRow& r : rows) {
            std::string state = r.missing ? " missing" : r.problem.empty() ? "" : " failed";
            if (r.edited)
                state += " edited";
            // One row per clip whatever its name: newline, tab and control bytes escaped.
            std::printf(
                "%s\t%s\t%d frames\t%.4g fps\t%.2f s\t%zu keyposes:", escapeText(r.relPath).c_str(),
                r.format.c_str(), r.frames, r.fps, r.duration, r.keyposes.size());
            for (int f : r.keyposes)
                std::printf(" %d", f);
            std::printf("%s\t%s\n", state.c_str(), curationText(r).c_str());
            if (!r.problem.empty())
                std::printf("\t%s\n", escapeText(r.problem).c_str());
        }
        return 0;
    });
}

int runEdit(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db, o.server);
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
            installStopHandlers(); // a signal stops between lines: every "ok N" line is stored
            for (int n = 1; !stopRequested() && std::getline(in, line); ++n) {
                const std::optional<EditCommand> cmd = parseEditScriptLine(line, scriptName, n);
                if (!cmd)
                    continue;
                const ClipRow row = resolveClip(*lib, cmd->clip);
                // One row per line: that frame's override alone, or the clip's reset.
                if (cmd->op == EditCommand::Op::Reset)
                    lib->resetEdits(row.id);
                else
                    lib->setOverride(row.id, cmd->frame,
                                     overrideFor(row, cmd->frame, cmd->op == EditCommand::Op::Add));
                std::printf("ok %d\n", n);
                std::fflush(stdout);
            }
            return stopRequested() ? stopExitCode() : 0;
        }
        const ClipRow row = resolveClip(*lib, o.clip);
        printUnchangedEdits(row, o.reset ? KeyposeEdits {} : lib->edits(row.id), o);
        // Each frame named is one row; the rest of the clip's overrides are left as they are.
        std::map<int, std::optional<bool>> changes;
        for (int f : o.add)
            changes[f] = overrideFor(row, f, true);
        for (int f : o.remove)
            changes[f] = overrideFor(row, f, false);
        if (o.reset)
            lib->resetEdits(row.id);
        lib->changeOverrides(row.id, changes);
        if (!o.exportPath.empty())
            lib->files().exportEdits(row.id, o.exportPath == "-" ? std::string() : o.exportPath);
        const ClipRow now = *lib->clip(row.id);
        std::printf("%s: %zu keyposes:", escapeText(now.relPath).c_str(), now.keyposes.size());
        for (int f : now.keyposes)
            std::printf(" %d", f);
        std::printf("%s\n", now.analysed ? "" : " (not analysed yet)");
        return 0;
    });
}

int runSimilar(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db, o.server);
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
        Library::SimilarOptions options;
        options.top = o.top;
        options.mirror = o.mirror;
        options.excludeQueryClip = o.excludeClip;
        options.bestPerClip = o.bestPerClip;
        const auto matches = lib->poses().similar(row.id, frame, options);
        std::map<std::int64_t, std::string> paths;
        for (const ClipRow& r : lib->clips())
            paths[r.id] = r.relPath;
        if (!o.json.empty()) {
            nlohmann::json out = nlohmann::json::array();
            for (const auto& m : matches) {
                nlohmann::json match = { { "id", m.clip }, { "frame", m.frame },
                    { "distance", m.distance }, { "mirrored", m.mirrored } };
                addPath(match, "clip", paths[m.clip]);
                out.push_back(std::move(match));
            }
            nlohmann::json query = { { "frame", frame } };
            addPath(query, "clip", row.relPath);
            const nlohmann::json doc
                = { { "query", query }, { "mirror", o.mirror }, { "exclude_clip", o.excludeClip },
                      { "best_per_clip", o.bestPerClip }, { "matches", out } };
            if (!writeOutput(o.json, dumpJson(doc)))
                return 1;
            if (o.json == "-")
                return 0;
        }
        int rank = 0;
        for (const auto& m : matches)
            std::printf("%3d  %.4f  %s:%d%s\n", ++rank, m.distance,
                escapeText(paths[m.clip]).c_str(), m.frame, m.mirrored ? "  (mirrored)" : "");
        return 0;
    });
}

int runForget(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db, o.server);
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
            if (lib->files().forget(r.id)) {
                std::printf("forgot %s\n", escapeText(r.relPath).c_str());
            } else {
                std::fprintf(stderr,
                    "%s: error: the file is still there; only missing clips "
                    "are forgotten\n",
                    escapeText(r.relPath).c_str());
                ++refused;
            }
        }
        return refused ? 1 : 0;
    });
}

int runTag(const LibraryOptions& o)
{
    return guarded([&] {
        // Every argument checked before anything is stored.
        if (o.setRating && (o.rating < 0 || o.rating > library::kMaxRating))
            throw library::LibraryError("--rating " + std::to_string(o.rating)
                + ": error: a rating is 0 to " + std::to_string(library::kMaxRating) + " stars");
        std::optional<library::ColourLabel> label;
        if (!o.label.empty())
            label = labelOption("--label", o.label);
        std::vector<std::string> add, remove;
        for (const std::string& t : o.addTags)
            add.push_back(library::normaliseTag(t));
        for (const std::string& t : o.removeTags)
            remove.push_back(library::normaliseTag(t));
        auto lib = Library::open(o.dir, o.db, o.server);
        // The rows read once: naming 2,500 clips took 57 s with a read of the library per clip.
        const std::vector<ClipRow> before = lib->clips();
        std::vector<std::int64_t> ids;
        for (const std::string& c : o.clips)
            ids.push_back(resolveClip(*lib, c, &before).id);
        // One transaction per option, one row per clip: tags another process adds meanwhile,
        // and its rating or label of other clips, are kept.
        if (o.setRating)
            lib->curating().setRating(ids, o.rating);
        if (label)
            lib->curating().setLabel(ids, *label);
        for (const std::string& t : add)
            lib->curating().addTag(ids, t);
        for (const std::string& t : remove)
            lib->curating().removeTag(ids, t);
        std::map<std::int64_t, ClipRow> after;
        for (ClipRow& r : lib->clips())
            after[r.id] = std::move(r);
        for (std::int64_t id : ids)
            if (const auto row = after.find(id); row != after.end())
                std::printf("%s\t%s\n", escapeText(row->second.relPath).c_str(),
                            curationText(row->second).c_str());
        return 0;
    });
}

int runTruth(const LibraryOptions& o)
{
    return guarded([&] {
        auto lib = Library::open(o.dir, o.db, o.server);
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

} // namespace keypose::cli
