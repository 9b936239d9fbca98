#include "core/keypose/extractor.h"

#include "core/keypose/matching.h"
#include "core/keypose/ward_mojena.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/signal/extrema.h"
#include "core/signal/hp_filter.h"
#include "core/signal/scales.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

namespace keypose {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string fmt(double v, int precision = 3)
{
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

// Raw speed (no filter) of rows [first, first + count) of the principal-joint series, for the
// lead-in test; its thresholds are multiples of the median, so the height scale is irrelevant.
std::vector<double> rawSpeed(const Eigen::MatrixXd& series, int first, int count)
{
    std::vector<double> out(std::max(0, count - 1));
    for (int i = 0; i + 1 < count; ++i)
        out[i] = (series.row(first + i + 1) - series.row(first + i)).norm();
    return out;
}

// A rest pose inserted before (or after) the capture shows as a speed spike in the first (last)
// few samples, far above the clip's median. Criterion of the reference implementation:
// spike = max(r0, r1, r2) > 5 × median; the excluded frames run up to the first sample whose
// speed is back under 2 × median (at most 30). `r` is ordered from the clip's end inwards.
int trimFromSpike(const std::vector<double>& r)
{
    constexpr double kSpike = 5.0;
    constexpr double kSettle = 2.0;
    constexpr int kMaxTrim = 30;
    if (r.size() < 20)
        return 0;
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    double median = sorted[sorted.size() / 2];
    if (sorted.size() % 2 == 0) {  // numpy's median: mean of the two middle values
        const double lowerMid = *std::max_element(sorted.begin(), sorted.begin() + sorted.size() / 2);
        median = 0.5 * (median + lowerMid);
    }
    if (!(std::max({r[0], r[1], r[2]}) > kSpike * median))
        return 0;
    int k = 0;
    while (k < std::min<int>(static_cast<int>(r.size()), kMaxTrim) && r[k] > kSettle * median)
        ++k;
    return k;
}

std::vector<int> offsetFrames(const std::vector<int>& samples, int offset)
{
    std::vector<int> out(samples.size());
    for (size_t i = 0; i < samples.size(); ++i)
        out[i] = samples[i] + offset;
    return out;
}

}  // namespace

LeadTrim detectLeadTrim(const Eigen::MatrixXd& series)
{
    constexpr int kWindow = 600;  // frames examined at each end
    const int frames = static_cast<int>(series.rows());
    const int count = std::min(frames, kWindow);
    LeadTrim trim;
    if (count < 21)
        return trim;
    trim.leadIn = trimFromSpike(rawSpeed(series, 0, count));
    std::vector<double> tail = rawSpeed(series, frames - count, count);
    std::reverse(tail.begin(), tail.end());
    trim.leadOut = trimFromSpike(tail);
    return trim;
}

Analysis analyze(const Clip& clip, const Params& paramsIn, const AnalyzeControl& control)
{
    // Checked between steps (and between filter blocks): a cancelled run stops within one block.
    auto checkpoint = [&](double fraction, const char* step) {
        if (control.cancel && control.cancel->load(std::memory_order_relaxed))
            throw AnalysisCancelled();
        if (control.progress)
            control.progress(fraction, step);
    };
    const auto t0 = Clock::now();
    paramsIn.validate();
    Analysis out;
    out.params = paramsIn;
    const Params& p = out.params;
    out.clip = clip.name();
    out.frames = clip.motion.frameCount();
    out.fps = p.fps > 0 ? p.fps : clip.motion.fps();
    const double dt = 1.0 / out.fps;
    out.warnings = clip.warnings;
    out.frameConvention =
        "0-based frame index of the file's motion rows; speed sample n (between used frames n and "
        "n+1) is reported as frame first_frame + n";

    out.roles = findRoles(clip.skeleton, p.roleMap);
    if (!out.roles.generic)
        for (int j : out.roles.joints)
            out.roleJoints.push_back(clip.skeleton.names[j]);
    out.warnings.insert(out.warnings.end(), out.roles.warnings.begin(), out.roles.warnings.end());
    out.bodyHeight = restBodyHeight(clip.skeleton, out.roles);
    if (!(out.bodyHeight > 0) || !std::isfinite(out.bodyHeight))
        throw AnalysisError(out.clip + ": the rest pose has no height (head not above the feet)");

    checkpoint(0.0, "kinematics");
    // Step 1: principal joints in the pelvis frame / height (Eq. 1), for every frame of the file:
    // the lead-in test below reads the same series.
    auto t = Clock::now();
    Eigen::MatrixXd series = principalJointSeries(clip, out.roles, 0, out.frames - 1,
                                                  p.heightNormalise ? out.bodyHeight : 0.0);
    out.timings.kinematics = msSince(t);

    // Inserted rest pose at either end (METHOD.md, "What real clips do").
    LeadTrim trim;
    if (p.leadIn < 0 || p.leadOut < 0) {
        const LeadTrim detected = detectLeadTrim(series);
        trim.leadIn = p.leadIn < 0 ? detected.leadIn : p.leadIn;
        trim.leadOut = p.leadOut < 0 ? detected.leadOut : p.leadOut;
    } else {
        trim = {p.leadIn, p.leadOut};
    }
    if (trim.leadIn + trim.leadOut > out.frames - 2) {
        out.warnings.push_back({"trim-ignored",
                                "lead-in/out of " + std::to_string(trim.leadIn + trim.leadOut) +
                                    " frames would leave too few frames; nothing excluded",
                                0});
        trim = {};
    }
    out.leadIn = trim.leadIn;
    out.leadOut = trim.leadOut;
    if (trim.leadIn > 0)
        out.warnings.push_back(
            {"leadin-excluded",
             "excluded frames 0–" + std::to_string(trim.leadIn - 1) +
                 " (inserted rest pose" + (trim.leadIn > 1 ? " and blend" : "") +
                 "); frames keep the file's numbering",
             0});
    if (trim.leadOut > 0)
        out.warnings.push_back({"leadout-excluded",
                                "excluded the last " + std::to_string(trim.leadOut) +
                                    " frame(s) (rest pose at the end)",
                                0});
    out.firstFrame = trim.leadIn;
    out.lastFrame = out.frames - 1 - trim.leadOut;
    const int used = out.lastFrame - out.firstFrame + 1;
    if (used < 4) {
        out.warnings.push_back({"too-short", "the clip has fewer than 4 frames: no keyposes", 0});
        out.lastFrame = std::max(out.lastFrame, out.firstFrame - 1);
        out.timings.total = msSince(t0);
        return out;
    }

    checkpoint(0.15, "speed");
    // Steps 2–3: low-pass and speed (Eqs. 2–3) over the used frames, in place.
    t = Clock::now();
    auto usedRows = series.middleRows(out.firstFrame, used);
    if (p.fc * dt >= 0.5)
        out.warnings.push_back({"lowpass-skipped",
                                "position low-pass skipped: fc = " + fmt(p.fc) +
                                    " Hz is at or above the Nyquist frequency " + fmt(0.5 / dt) + " Hz",
                                0});
    else
        hpLowPassColumns(usedRows, p.fc, dt);
    out.speed.resize(used - 1);
    for (int n = 0; n + 1 < used; ++n)
        out.speed[n] = (usedRows.row(n + 1) - usedRows.row(n)).norm() / dt;
    series = Eigen::MatrixXd();  // the hour-long case: free 48 × N doubles before the bank

    // Step 4: candidates.
    const std::vector<int> candidateSamples = localMinima({out.speed.data(), size_t(out.speed.size())});
    const int nc = static_cast<int>(candidateSamples.size());
    out.candidates.resize(nc);
    for (int c = 0; c < nc; ++c)
        out.candidates[c].frame = candidateSamples[c] + out.firstFrame;
    const std::vector<double> hz = scaleList(p.fmax, p.fmin, p.rf);
    for (Candidate& c : out.candidates)
        c.chain.reserve(hz.size());  // exact: growth by doubling would waste half of ~60 MB

    // Step 5: the filter bank; u_i(m) = |F[V,f_i](m) − F[V,f_i/2](m)| (Eq. 4).
    // Solved in blocks of scales: the bank's interleaved solves are faster than one by one,
    // and a block bounds the memory of hour-long clips (16 × N doubles).
    constexpr size_t kBlock = 8;
    const std::span<const double> v(out.speed.data(), size_t(out.speed.size()));
    Eigen::MatrixXd bank(out.speed.size(), 2 * kBlock);
    std::vector<std::vector<int>> levelSamples(hz.size());
    out.scales.resize(hz.size());
    bool warnedNyquist = false;
    for (size_t b0 = 0; b0 < hz.size(); b0 += kBlock) {
        checkpoint(0.2 + 0.6 * double(b0) / double(hz.size()), "filter bank");
        const size_t nb = std::min(kBlock, hz.size() - b0);
        std::vector<double> cutoffs;
        std::vector<int> column(2 * nb, -1);  // bank column of F[V, f_i] / F[V, f_i/2], -1 = V
        for (size_t q = 0; q < 2 * nb; ++q) {
            const double f = q % 2 == 0 ? hz[b0 + q / 2] : hz[b0 + q / 2] / 2;
            if (f * dt < 0.5) {
                column[q] = static_cast<int>(cutoffs.size());
                cutoffs.push_back(f);
            } else if (!warnedNyquist) {
                out.warnings.push_back({"scale-above-nyquist",
                                        "scales at or above the Nyquist frequency " + fmt(0.5 / dt) +
                                            " Hz are used unfiltered",
                                        0});
                warnedNyquist = true;
            }
        }
        if (!cutoffs.empty())
            hpLowPassBank(v, cutoffs, dt, bank.leftCols(static_cast<Eigen::Index>(cutoffs.size())));
        for (size_t q = 0; q < nb; ++q) {
            const size_t i = b0 + q;
            const double* fine = column[2 * q] >= 0 ? bank.col(column[2 * q]).data() : v.data();
            const double* half = column[2 * q + 1] >= 0 ? bank.col(column[2 * q + 1]).data() : v.data();
            ScaleLevel& level = out.scales[i];
            level.hz = hz[i];
            level.edgeZone = static_cast<int>(std::ceil(0.9 / hz[i] / dt));
            levelSamples[i] = localMinima({fine, v.size()});
            level.minima = offsetFrames(levelSamples[i], out.firstFrame);
            level.u.resize(levelSamples[i].size());
            for (size_t m = 0; m < levelSamples[i].size(); ++m)
                level.u[m] = std::abs(fine[levelSamples[i][m]] - half[levelSamples[i][m]]);
        }
    }
    out.timings.filter = msSince(t);

    // Steps 6–7: chains down the scales and intensities U(c) = Σ_i u_i(chain_i(c)).
    checkpoint(0.8, "correspondence");
    t = Clock::now();
    std::vector<int> previous = candidateSamples;
    std::vector<int> previousOwner(nc);
    std::iota(previousOwner.begin(), previousOwner.end(), 0);
    for (size_t i = 0; i < hz.size(); ++i) {
        ScaleLevel& level = out.scales[i];
        const std::vector<int> link = matchLevels(previous, levelSamples[i]);
        level.candidate.assign(link.size(), -1);
        for (size_t m = 0; m < link.size(); ++m) {
            if (link[m] < 0 || previousOwner[link[m]] < 0)
                continue;
            const int owner = previousOwner[link[m]];
            level.candidate[m] = owner;
            Candidate& c = out.candidates[owner];
            c.intensity += level.u[m];
            c.chain.push_back({static_cast<int>(i) + 1, level.hz, level.minima[m], level.u[m]});
        }
        previous = levelSamples[i];
        previousOwner = level.candidate;
    }
    out.timings.matching = msSince(t);

    // Steps 8–9: Ward + Mojena; delete the cluster holding the lowest intensity.
    checkpoint(0.95, "clustering");
    t = Clock::now();
    std::vector<double> intensity(nc);
    for (int c = 0; c < nc; ++c)
        intensity[c] = out.candidates[c].intensity;
    const WardMojena wm = wardMojena(intensity, p.k);
    Clustering& cl = out.clustering;
    cl.fusionLevels = wm.fusionLevels;
    cl.threshold = wm.threshold;
    cl.count = wm.clusters;
    cl.stopStage = wm.stopStage;
    cl.note = wm.note;
    cl.sizes.assign(wm.clusters, 0);
    cl.means.assign(wm.clusters, 0.0);
    for (int c = 0; c < nc; ++c) {
        out.candidates[c].cluster = wm.labels[c];
        cl.sizes[wm.labels[c]] += 1;
        cl.means[wm.labels[c]] += intensity[c];
    }
    for (int k = 0; k < wm.clusters; ++k)
        cl.means[k] /= std::max(1, cl.sizes[k]);
    if (nc == 0) {
        out.warnings.push_back({"no-candidates", "the speed curve has no local minimum", 0});
    } else if (wm.clusters <= 1) {
        for (auto& c : out.candidates)
            c.keypose = c.intensity > 0;
        out.warnings.push_back(
            {"one-cluster",
             "only one cluster (" + (wm.note.empty() ? std::string("no fusion level exceeds Mojena's bound") : wm.note) +
                 "): every candidate with U > 0 is kept",
             0});
    } else {
        const int lowest = static_cast<int>(std::min_element(intensity.begin(), intensity.end()) -
                                            intensity.begin());
        cl.deletedCluster = wm.labels[lowest];
        for (auto& c : out.candidates)
            c.keypose = c.cluster != cl.deletedCluster;
    }
    // Ranks: descending intensity, ties by earlier frame.
    std::vector<int> order(nc);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return intensity[a] > intensity[b]; });
    for (int r = 0; r < nc; ++r)
        out.candidates[order[r]].rank = r + 1;
    for (const auto& c : out.candidates)
        if (c.keypose)
            out.keyposes.push_back(c.frame);
    out.timings.clustering = msSince(t);
    out.timings.total = msSince(t0);
    checkpoint(1.0, "done");
    return out;
}

Eigen::VectorXd Analysis::filteredSpeed(double hz) const
{
    Eigen::VectorXd y = speed;
    if (y.size() >= 3 && hz / fps < 0.5)
        hpLowPass({y.data(), size_t(y.size())}, hz, 1.0 / fps);
    return y;
}

std::vector<int> Analysis::ranking() const
{
    std::vector<int> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return candidates[a].rank < candidates[b].rank; });
    return order;
}

}  // namespace keypose
