#include "app/compare_command.h"

#include "app/cli_output.h"
#include "app/clip_homes.h"

#include "core/clipdata/clip_pipeline.h"
#include "core/evaluation/fmeasure.h"
#include "core/evaluation/methods.h"
#include "core/evaluation/presets.h"
#include "core/evaluation/reconstruction.h"
#include "core/evaluation/truth.h"
#include "core/keypose/extractor.h"
#include "core/model/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

namespace keypose::cli {
namespace {

namespace fs = std::filesystem;

struct Cell {
    MethodSettings settings;
    std::vector<int> keyposes;
    std::optional<Score> score; // with ground truth frames
    // The clip rebuilt from the keyposes, and from uniform sampling with as many.
    ReconstructionError reconstruction, uniform;
    std::string error; // the method failed on this clip
};

struct Row {
    std::string clip, name, truthPath, category, preset;
    std::optional<GroundTruth> truth;
    std::optional<int> paperCount; // paper_counts.json: a count, no frames
    std::vector<Cell> cells; // one per method, in keyposeMethods() order
    std::string error; // the clip failed
};

// "paper_counts.json" (docs/formats.md, "Evaluation"): clip file name → category and the
// paper's ground-truth count, for clips whose truth frames are not available.
struct PaperCount {
    std::string category;
    int count = 0;
};
std::map<std::string, PaperCount> loadPaperCounts(const std::string& dir)
{
    std::map<std::string, PaperCount> out;
    const fs::path path = fs::path(dir.empty() ? "." : dir) / "paper_counts.json";
    std::ifstream in(path);
    if (!in)
        return out;
    try {
        const nlohmann::json j = nlohmann::json::parse(in);
        if (j.value("format", "") != "keypose-paper-counts")
            throw std::runtime_error("not a keypose-paper-counts file");
        for (const auto& [clip, v] : j.at("clips").items())
            out[clip] = { v.at("category").get<std::string>(), v.at("count").get<int>() };
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: warning: ignored: %s\n", path.string().c_str(), e.what());
        out.clear();
    }
    return out;
}

Row compareOne(const std::string& path, const CompareOptions& options, const ClipHomes& homes)
{
    Row row;
    row.clip = path;
    row.name = fs::path(path).filename().string();
    try {
        row.truth = homes.findTruth(path, row.truthPath);
        if (row.truth) {
            row.category = row.truth->category;
        } else {
            const std::string dir = options.truthDir.empty() ? fs::path(path).parent_path().string()
                                                             : options.truthDir;
            const auto counts = loadPaperCounts(dir);
            const auto it = counts.find(row.name);
            if (it == counts.end())
                throw std::runtime_error(row.truthPath + ": error: no ground truth for " + path
                    + " (nor a count for it in " + (fs::path(dir) / "paper_counts.json").string()
                    + ")");
            row.paperCount = it->second.count;
            row.category = it->second.category;
        }
        std::string warning;
        const Preset* preset = choosePreset(options.preset, row.category, &warning);
        if (!warning.empty())
            std::fprintf(stderr, "%s: warning: %s\n", path.c_str(), warning.c_str());
        row.preset = preset ? preset->category : "";

        // Once: every method reads it (the one pipeline, core/clipdata/clip_pipeline).
        const OpenedClip opened = openClip(homes.folder(), homes.refOf(path), options.params);
        const Clip& clip = *opened.clip;
        const Analysis& a = *opened.analysis;
        const ReconstructionSpan span = reconstructionSpan(a);
        const ReconstructionBase base = reconstructionBase(clip, span); // shared by the methods
        for (const KeyposeMethod& m : keyposeMethods()) {
            Cell cell;
            try {
                cell.settings = presetMethodSettings(m, preset);
                cell.keyposes = m.run(clip, a, cell.settings);
                if (row.truth)
                    cell.score = scoreKeyposes(
                        cell.keyposes, row.truth->frames, row.truth->scoreOptions());
                cell.reconstruction = reconstruct(clip, span, cell.keyposes, &base).error;
                cell.uniform = reconstruct(clip, span,
                    uniformKeyposes(span.first, span.last, cell.reconstruction.keyposes), &base)
                                   .error;
            } catch (const std::exception& e) {
                cell.error = path + ": error: " + m.name + ": " + e.what();
            }
            row.cells.push_back(std::move(cell));
        }
    } catch (...) {
        row.error = currentClipError(path);
    }
    return row;
}

struct Mean {
    double p = 0, r = 0, f = 0;
    int n = 0;
    double rec = 0; // reconstruction mean error, summed over the recN clips that have one
    int recN = 0;
};

bool anyScored(const std::vector<Mean>& means)
{
    return std::any_of(means.begin(), means.end(), [](const Mean& m) { return m.n > 0; });
}

// Categories in Table 4's order, then any other in the order first met.
std::vector<std::string> categoryOrder(const std::vector<Row>& rows)
{
    std::vector<std::string> order;
    for (const Preset& p : presets())
        order.push_back(p.category);
    for (const Row& r : rows)
        if (!r.category.empty() && std::find(order.begin(), order.end(), r.category) == order.end())
            order.push_back(r.category);
    return order;
}

std::string cellText(const Cell& c, bool pr)
{
    char buf[64];
    if (!c.error.empty())
        return "error";
    if (!c.score)
        return "-";
    if (pr)
        std::snprintf(
            buf, sizeof buf, "%.2f/%.2f/%.2f", c.score->precision, c.score->recall, c.score->f);
    else
        std::snprintf(buf, sizeof buf, "%.3f", c.score->f);
    return buf;
}

// The reconstruction column: the mean error in body heights, "-" without a figure.
std::string recText(double mean)
{
    char buf[32];
    if (!std::isfinite(mean))
        return "-";
    std::snprintf(buf, sizeof buf, "%.4f", mean);
    return buf;
}

std::string meanText(const Mean& m, bool pr)
{
    char buf[64];
    if (m.n == 0)
        return "-";
    if (pr)
        std::snprintf(buf, sizeof buf, "%.2f/%.2f/%.2f", m.p / m.n, m.r / m.n, m.f / m.n);
    else
        std::snprintf(buf, sizeof buf, "%.3f", m.f / m.n);
    return buf;
}

nlohmann::json scoreJson(const Score& s)
{
    return { { "precision", s.precision }, { "recall", s.recall }, { "f", s.f },
        { "correct", s.correct }, { "detected_in_span", s.detectedInSpan }, { "truth", s.truth },
        { "tolerance", s.tolerance }, { "span", { s.span.first, s.span.last } } };
}

} // namespace

int runCompare(const CompareOptions& options)
{
    try { // a wrong preset is the user's error, before any clip is read
        if (!options.preset.empty() && options.preset != "auto")
            preset(options.preset);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
    if (!options.plotPath.empty() && !options.plot) {
        std::fprintf(stderr, "error: --plot needs a build with Qt (KEYPOSE_GUI=ON)\n");
        return 2;
    }
    const std::vector<KeyposeMethod>& methods = keyposeMethods();
    const auto homes
        = ClipHomes::open(options.truthDir, options.libraryDir, options.dbDir, options.load);
    if (!homes)
        return 2;
    std::vector<Row> rows;
    for (const std::string& clip : options.clips)
        rows.push_back(compareOne(clip, options, *homes));

    // Per category and method: the mean of the clips' P / R / F (as Fig. 9 averages clips).
    std::map<std::string, std::vector<Mean>> means;
    int failures = 0;
    for (const Row& r : rows) {
        if (!r.error.empty()) {
            std::fprintf(stderr, "%s\n", r.error.c_str());
            ++failures;
            continue;
        }
        std::vector<Mean>& m = means.try_emplace(r.category, methods.size()).first->second;
        for (size_t i = 0; i < methods.size(); ++i) {
            const Cell& c = r.cells[i];
            if (!c.error.empty()) {
                std::fprintf(stderr, "%s\n", c.error.c_str());
                ++failures;
            } else if (c.score) {
                m[i].p += c.score->precision, m[i].r += c.score->recall, m[i].f += c.score->f;
                ++m[i].n;
                if (std::isfinite(c.reconstruction.mean))
                    m[i].rec += c.reconstruction.mean, ++m[i].recN;
            }
        }
    }

    // The table: a header of method names, a line per category, its clips, its mean.
    FILE* out = options.jsonPath == "-" ? stderr : stdout;
    int first = 12;
    for (const Row& r : rows)
        first = std::max(first, int(r.name.size()) + 2);
    std::vector<int> width;
    for (const KeyposeMethod& m : methods)
        width.push_back(std::max(int(m.name.size()), options.pr ? 14 : 5));
    // Each method's column is followed by "rec": its reconstruction error (mean, body heights).
    std::fprintf(out, "%-*s", first, options.pr ? "clip (P/R/F; rec)" : "clip (F; rec)");
    for (size_t i = 0; i < methods.size(); ++i)
        std::fprintf(out, "  %*s %6s", width[i], methods[i].name.c_str(), "rec");
    std::fprintf(out, "\n");
    const std::vector<std::string> order = categoryOrder(rows);
    for (const std::string& category : order) {
        bool any = false;
        for (const Row& r : rows) {
            if (!r.error.empty() || r.category != category || !r.truth)
                continue;
            if (!any)
                std::fprintf(out, "%s (preset %s)\n", category.c_str(),
                    r.preset.empty() ? "none: defaults" : r.preset.c_str());
            any = true;
            std::fprintf(out, "  %-*s", first - 2, r.name.c_str());
            for (size_t i = 0; i < methods.size(); ++i)
                std::fprintf(out, "  %*s %6s", width[i], cellText(r.cells[i], options.pr).c_str(),
                    r.cells[i].error.empty() ? recText(r.cells[i].reconstruction.mean).c_str()
                                             : "-");
            std::fprintf(out, "\n");
        }
        if (!any)
            continue;
        const std::vector<Mean>& m = means.at(category);
        std::fprintf(out, "  %-*s", first - 2, ("mean (" + std::to_string(m[0].n) + ")").c_str());
        for (size_t i = 0; i < methods.size(); ++i)
            std::fprintf(out, "  %*s %6s", width[i], meanText(m[i], options.pr).c_str(),
                recText(m[i].recN ? m[i].rec / m[i].recN : std::nan("")).c_str());
        std::fprintf(out, "\n");
    }
    bool countsHeader = false;
    for (const Row& r : rows) {
        if (!r.error.empty() || !r.paperCount)
            continue;
        if (!countsHeader)
            std::fprintf(out,
                "count vs paper (no truth frames: keyposes found in the whole clip; "
                "the paper's ground-truth count)\n");
        countsHeader = true;
        std::fprintf(out, "  %-*s", first - 2, r.name.c_str());
        for (size_t i = 0; i < methods.size(); ++i) {
            const std::string n = r.cells[i].error.empty()
                ? std::to_string(r.cells[i].keyposes.size()) + "/" + std::to_string(*r.paperCount)
                : std::string("error");
            std::fprintf(out, "  %*s %6s", width[i], n.c_str(),
                r.cells[i].error.empty() ? recText(r.cells[i].reconstruction.mean).c_str() : "-");
        }
        std::fprintf(out, "  (%s)\n", r.category.c_str());
    }
    for (const Row& r : rows)
        if (!r.error.empty())
            std::fprintf(out, "  %-*s  (not scored)\n", first - 2, r.name.c_str());

    if (!options.jsonPath.empty()) {
        nlohmann::json doc { { "format", "keypose-compare" }, { "version", 1 },
            { "preset", options.preset }, { "methods", nlohmann::json::array() },
            { "clips", nlohmann::json::array() }, { "categories", nlohmann::json::array() } };
        for (const KeyposeMethod& m : methods)
            doc["methods"].push_back({ { "name", m.name }, { "title", m.title } });
        for (const Row& r : rows) {
            nlohmann::json j { { "clip", r.clip }, { "truth_file", r.truthPath } };
            if (!r.error.empty()) {
                j["error"] = r.error;
                doc["clips"].push_back(j);
                continue;
            }
            j["category"] = r.category;
            j["preset"] = r.preset.empty() ? nlohmann::json() : nlohmann::json(r.preset);
            if (r.paperCount)
                j["paper_count"] = *r.paperCount;
            j["results"] = nlohmann::json::array();
            for (size_t i = 0; i < methods.size(); ++i) {
                const Cell& c = r.cells[i];
                nlohmann::json cj { { "method", methods[i].name }, { "settings", c.settings } };
                if (!c.error.empty()) {
                    cj["error"] = c.error;
                } else {
                    cj["keyposes"] = c.keyposes;
                    if (c.score)
                        cj.update(scoreJson(*c.score));
                    cj["reconstruction"] = reconstructionJson(c.reconstruction);
                    cj["uniform_reconstruction"] = reconstructionJson(c.uniform);
                }
                j["results"].push_back(cj);
            }
            doc["clips"].push_back(j);
        }
        for (const std::string& category : order) {
            const auto it = means.find(category);
            if (it == means.end() || !anyScored(it->second))
                continue;
            nlohmann::json cj { { "category", category }, { "means", nlohmann::json::array() } };
            for (size_t i = 0; i < methods.size(); ++i) {
                const Mean& m = it->second[i];
                nlohmann::json mj { { "method", methods[i].name }, { "clips", m.n } };
                if (m.n)
                    mj.update({ { "precision", m.p / m.n }, { "recall", m.r / m.n },
                        { "f", m.f / m.n } });
                if (m.recN)
                    mj["reconstruction_mean"] = m.rec / m.recN;
                cj["means"].push_back(mj);
            }
            doc["categories"].push_back(cj);
        }
        if (writeJsonOutput(doc, options.jsonPath) != 0)
            return 1;
    }

    if (!options.plotPath.empty()) {
        ComparePlot plot { "F-measure per category (mean over clips; each method with its preset)",
            "F", {}, {}, {} };
        for (const KeyposeMethod& m : methods)
            plot.series.push_back(m.name);
        plot.values.resize(methods.size());
        for (const std::string& category : order) {
            const auto it = means.find(category);
            if (it == means.end() || !anyScored(it->second))
                continue;
            plot.groups.push_back(category);
            for (size_t i = 0; i < methods.size(); ++i)
                plot.values[i].push_back(
                    it->second[i].n ? it->second[i].f / it->second[i].n : std::nan(""));
        }
        const std::string error
            = options.plot(plot, options.plotPath, options.plotWidth, options.plotHeight);
        if (!error.empty()) {
            std::fprintf(stderr, "%s\n", error.c_str());
            return 1;
        }
    }
    return failures ? 1 : 0;
}

} // namespace keypose::cli
