#include "app/eval_command.h"

#include "app/cli_output.h"
#include "app/clip_homes.h"

#include "core/clipdata/clip_pipeline.h"
#include "core/evaluation/fmeasure.h"
#include "core/evaluation/truth.h"
#include "core/keypose/extractor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

namespace keypose::cli {
namespace {

struct Row {
    std::string clip;
    std::string truthPath;
    std::optional<GroundTruth> truth;
    std::optional<Score> score;
    std::string method;
    std::string preset; // the preset used, "" none
    MethodSettings settings; // what the method ran with
    std::optional<ReconstructionError> reconstruction, uniform; // --reconstruction
    std::string error;
};

Row evalOne(const std::string& path, const EvalOptions& options, const ClipHomes& homes)
{
    Row row;
    row.method = options.method;
    row.clip = path;
    try {
        row.truth = homes.findTruth(path, row.truthPath);
        if (!row.truth)
            throw std::runtime_error(row.truthPath + ": error: no ground truth for " + path);
        const OpenedClip opened = openClip(homes.folder(), homes.refOf(path), options.params);
        const Clip& clip = *opened.clip;
        const Analysis& a = *opened.analysis;
        std::string warning;
        const Preset* preset = choosePreset(options.preset, row.truth->category, &warning);
        if (!warning.empty())
            std::fprintf(stderr, "%s: warning: %s\n", row.truthPath.c_str(), warning.c_str());
        row.preset = preset ? preset->category : "";
        const KeyposeMethod& method = keyposeMethod(options.method);
        row.settings = presetMethodSettings(method, preset, options.settings);
        const std::vector<int> keyposes = method.run(clip, a, row.settings);
        row.score = scoreKeyposes(keyposes, row.truth->frames, row.truth->scoreOptions());
        if (options.reconstruction) {
            // The uniform baseline keeps as many keyposes as the method found.
            const ReconstructionSpan span = reconstructionSpan(a);
            const ReconstructionBase base = reconstructionBase(clip, span);
            row.reconstruction = reconstruct(clip, span, keyposes, &base).error;
            row.uniform = reconstruct(clip, span,
                uniformKeyposes(span.first, span.last, row.reconstruction->keyposes), &base)
                              .error;
        }
    } catch (...) {
        row.error = currentClipError(path);
    }
    return row;
}

nlohmann::json rowJson(const Row& r)
{
    nlohmann::json j { { "clip", r.clip }, { "truth_file", r.truthPath } };
    if (!r.score) {
        j["error"] = r.error;
        return j;
    }
    const Score& s = *r.score;
    nlohmann::json pairs = nlohmann::json::array();
    for (auto [d, t] : s.pairs)
        pairs.push_back({ d, t });
    j.update({ { "category", r.truth->category }, { "method", r.method },
        { "precision", s.precision },
        { "preset", r.preset.empty() ? nlohmann::json() : nlohmann::json(r.preset) },
        { "settings", r.settings }, { "recall", s.recall }, { "f", s.f }, { "correct", s.correct },
        { "detected", s.detected }, { "detected_in_span", s.detectedInSpan }, { "truth", s.truth },
        { "tolerance", s.tolerance }, { "span", { s.span.first, s.span.last } },
        { "pairs", pairs } });
    if (r.reconstruction) {
        j["reconstruction"] = reconstructionJson(*r.reconstruction);
        j["uniform_reconstruction"] = reconstructionJson(*r.uniform);
    }
    return j;
}

} // namespace

int runEval(const EvalOptions& options)
{
    try { // a wrong method or parameter name is the user's error, before any clip is read
        const KeyposeMethod& method = keyposeMethod(options.method);
        resolveSettings(method, options.settings);
        if (!options.preset.empty() && options.preset != "auto")
            presetMethodSettings(method, &preset(options.preset), options.settings);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
    const auto homes
        = ClipHomes::open(options.truthDir, options.libraryDir, options.dbDir, options.load);
    if (!homes)
        return 2;
    std::vector<Row> rows;
    for (const std::string& clip : options.clips)
        rows.push_back(evalOne(clip, options, *homes));

    FILE* table = options.jsonPath == "-" ? stderr : stdout;
    int width = 4;
    for (const Row& r : rows)
        width = std::max(width, int(std::filesystem::path(r.clip).filename().string().size()));
    std::fprintf(table, "%-*s %-11s %5s %5s %5s %6s  %5s %5s %5s", width, "clip", "category",
        "truth", "found", "right", "tol", "P", "R", "F");
    // Reconstruction columns: the method's then uniform sampling's mean / max error (body
    // heights) and velocity error (body heights per second).
    if (options.reconstruction)
        std::fprintf(
            table, "  %7s %7s %7s  %7s %7s %7s", "rmean", "rmax", "rvel", "umean", "umax", "uvel");
    std::fprintf(table, "\n");
    auto recText = [&](const ReconstructionError& e) {
        if (e.frames == 0)
            std::fprintf(table, "  %7s %7s %7s", "-", "-", "-");
        else
            std::fprintf(table, "  %7.4f %7.4f %7.4f", e.mean, e.max, e.velocity);
    };
    // Sums of the figures over the clips that have them, for the mean row.
    struct Sum {
        double mean = 0, max = 0, velocity = 0;
        int clips = 0;
        void add(const ReconstructionError& e)
        {
            if (e.frames == 0)
                return;
            mean += e.mean, max += e.max, velocity += e.velocity;
            ++clips;
        }
        ReconstructionError average() const
        {
            ReconstructionError out;
            out.frames = clips; // 0: "-"
            if (clips > 0)
                out.mean = mean / clips, out.max = max / clips, out.velocity = velocity / clips;
            return out;
        }
    } recSum, uniSum;
    double sumP = 0, sumR = 0, sumF = 0;
    int scored = 0, failures = 0;
    for (const Row& r : rows) {
        const std::string name = std::filesystem::path(r.clip).filename().string();
        if (!r.score) {
            std::fprintf(stderr, "%s\n", r.error.c_str());
            std::fprintf(table, "%-*s %s\n", width, name.c_str(), "(not scored)");
            ++failures;
            continue;
        }
        const Score& s = *r.score;
        std::fprintf(table, "%-*s %-11s %5d %5d %5d %6.2f  %5.3f %5.3f %5.3f", width, name.c_str(),
            r.truth->category.c_str(), s.truth, s.detectedInSpan, s.correct, s.tolerance,
            s.precision, s.recall, s.f);
        if (r.reconstruction) {
            recText(*r.reconstruction);
            recText(*r.uniform);
            recSum.add(*r.reconstruction);
            uniSum.add(*r.uniform);
        }
        std::fprintf(table, "\n");
        if (r.truth->clip != name)
            std::fprintf(stderr, "%s: warning: the ground truth names clip '%s', not '%s'\n",
                r.truthPath.c_str(), r.truth->clip.c_str(), name.c_str());
        sumP += s.precision, sumR += s.recall, sumF += s.f;
        ++scored;
    }
    // The mean of the per-clip values (as Fig. 9 averages clips), not a pooled count.
    if (scored > 0) {
        std::fprintf(table, "%-*s %-11s %5s %5s %5s %6s  %5.3f %5.3f %5.3f", width, "mean", "", "",
            "", "", "", sumP / scored, sumR / scored, sumF / scored);
        if (options.reconstruction) {
            recText(recSum.average());
            recText(uniSum.average());
        }
        std::fprintf(table, "\n");
    }

    if (!options.jsonPath.empty()) {
        nlohmann::json doc { { "format", "keypose-eval" }, { "version", 1 },
            { "method", options.method },
            { "preset",
                options.preset.empty() ? nlohmann::json() : nlohmann::json(options.preset) },
            { "clips", nlohmann::json::array() } };
        for (const Row& r : rows)
            doc["clips"].push_back(rowJson(r));
        if (scored > 0)
            doc["mean"] = { { "precision", sumP / scored }, { "recall", sumR / scored },
                { "f", sumF / scored }, { "clips", scored } };
        if (writeJsonOutput(doc, options.jsonPath) != 0)
            return 1;
    }
    return failures ? 1 : 0;
}

} // namespace keypose::cli
