#include "app/analyze_command.h"

#include "core/clipdata/clip_pipeline.h"
#include "core/clipdata/folder_home.h"
#include "core/io/analysis_json.h"
#include "core/keypose/extractor.h"
#include "core/kinematics/role_mapping_store.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>
#include <unistd.h>

namespace keypose::cli {
namespace {

struct Outcome {
    std::optional<Analysis> analysis;
    std::string error;  // "file:line: error: ..." when the clip failed
};

Outcome analyseOne(const std::string& path, const AnalyzeOptions& options, const FolderHome& home)
{
    Outcome out;
    try {
        // The one pipeline (core/clipdata/clip_pipeline): load, the mapping remembered for the
        // clip's skeleton when it is given none, analyse.
        PipelineOptions pipeline;
        pipeline.strictMappings = true; // --mapping-store named: its damage is the clip's error
        OpenedClip opened = openClip(home, ClipRef(path), options.params, pipeline);
        out.analysis = std::move(*opened.analysis);
        // A mapping given is remembered for the clip's skeleton (only once it analysed: a
        // mapping naming joints the skeleton lacks is not).
        if (const auto store = home.roleMappings(); store && !options.params.roleMap.empty())
            store->remember(skeletonSignature(opened.clip->skeleton), options.params.roleMap);
        out.analysis->timings.load = opened.loadMs;
        out.analysis->timings.total += opened.loadMs;
    } catch (const ParseError& e) {
        out.error = e.what();
    } catch (const AnalysisError& e) {
        out.error = path + ": error: " + e.what();
    } catch (const std::bad_alloc&) {
        out.error = path + ": error: out of memory while loading";
    } catch (const std::exception& e) {
        out.error = path + ": error: " + e.what();
    }
    return out;
}

// A one-line bar on stderr, redrawn in place; only when stderr is a terminal.
class ProgressBar {
public:
    ProgressBar(int total, bool enabled) : m_total(total), m_enabled(enabled && isatty(2)) {}
    void step(const std::string& name)
    {
        if (!m_enabled)
            return;
        std::lock_guard lock(m_mutex);
        ++m_done;
        constexpr int kWidth = 30;
        const int filled = m_total ? m_done * kWidth / m_total : kWidth;
        std::fprintf(stderr, "\r[%.*s%*s] %d/%d %-30.30s", filled, "##############################",
                     kWidth - filled, "", m_done, m_total, name.c_str());
        if (m_done == m_total)
            std::fprintf(stderr, "\r%*s\r", kWidth + 50, "");
        std::fflush(stderr);
    }

private:
    int m_total;
    int m_done = 0;
    bool m_enabled;
    std::mutex m_mutex;
};

void printSummary(const Analysis& a)
{
    std::printf("%s: %d frames @ %.4g fps, %zu candidates, %zu scales, %d cluster(s), %zu keyposes:",
                a.clip.c_str(), a.frames, a.fps, a.candidates.size(), a.scales.size(),
                a.clustering.count, a.keyposes.size());
    for (int f : a.keyposes)
        std::printf(" %d", f);
    std::printf("\n");
}

}  // namespace

int runAnalyze(const AnalyzeOptions& options)
{
    const int n = static_cast<int>(options.clips.size());
    std::vector<Outcome> outcomes(n);
    FolderHomeOptions homeOptions;
    homeOptions.load = options.load;
    if (!options.mappingStore.empty())
        homeOptions.mappings = std::make_shared<RoleMappingStore>(options.mappingStore);
    const FolderHome home(std::move(homeOptions));
    int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
    jobs = std::clamp(jobs, 1, std::max(1, n));

    ProgressBar bar(n, options.progress && n > 1);
    std::atomic<int> next{0};
    auto worker = [&] {
        for (int i = next++; i < n; i = next++) {
            outcomes[i] = analyseOne(options.clips[i], options, home);
            bar.step(options.clips[i]);
        }
    };
    std::vector<std::jthread> pool;
    for (int t = 1; t < jobs; ++t)
        pool.emplace_back(worker);
    worker();
    pool.clear();  // joins

    int failures = 0;
    for (int i = 0; i < n; ++i) {
        const Outcome& o = outcomes[i];
        if (!o.analysis) {
            ++failures;
            std::fprintf(stderr, "%s\n", o.error.c_str());
            continue;
        }
        for (const Warning& w : o.analysis->warnings)
            std::fprintf(stderr, "%s: warning: %s\n", options.clips[i].c_str(), w.message.c_str());
        if (options.jsonPath != "-")
            printSummary(*o.analysis);
    }

    // One clip: one object; several: an array in input order, a failed clip as {clip, error}.
    if (!options.jsonPath.empty() && !(n == 1 && failures == 1)) {
        std::ofstream file;
        if (options.jsonPath != "-")
            file.open(options.jsonPath, std::ios::binary | std::ios::trunc);
        std::ostream& out = options.jsonPath == "-" ? std::cout : file;
        if (n > 1)
            out << "[\n";
        for (int i = 0; i < n; ++i) {
            if (i)
                out << ",\n";
            if (outcomes[i].analysis)
                writeJson(out, *outcomes[i].analysis, options.full);
            else
                out << nlohmann::json{{"clip", options.clips[i]}, {"error", outcomes[i].error}}.dump();
        }
        out << (n > 1 ? "\n]\n" : "\n");
        out.flush();
        if (!out) {
            std::fprintf(stderr, "%s: error: cannot write the JSON output\n", options.jsonPath.c_str());
            ++failures;
        }
    }
    if (!options.csvPath.empty()) {
        std::ofstream out(options.csvPath);
        out << "clip,frame,time,intensity,rank\n";
        for (const Outcome& o : outcomes) {
            if (!o.analysis)
                continue;
            for (const Candidate& c : o.analysis->candidates)
                if (c.keypose)
                    out << o.analysis->clip << ',' << c.frame << ',' << o.analysis->timeOf(c.frame)
                        << ',' << c.intensity << ',' << c.rank << '\n';
        }
        if (!out) {
            std::fprintf(stderr, "%s: error: cannot write the CSV output\n", options.csvPath.c_str());
            ++failures;
        }
    }
    return failures == 0 ? 0 : 1;
}

}  // namespace keypose::cli
