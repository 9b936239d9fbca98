#include "core/keypose/extractor.h"

#include "core/formats/limits.h"
#include "core/keypose/chains.h"
#include "core/keypose/scale_levels.h"
#include "core/keypose/selection.h"
#include "core/keypose/speed_stream.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/signal/hp_filter.h"
#include "core/signal/scales.h"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <sstream>

namespace keypose {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// NaN or ±inf anywhere in the channels makes every later number meaningless: refuse, naming
// the first one (the readers accept what strtod accepts, e.g. "nan" and "inf").
void requireFinite(const Clip& clip)
{
    // A float is NaN or ±inf exactly when its exponent bits are all ones. As an integer test
    // the loop vectorises (~20 ms for an hour at 120 fps; Eigen's allFinite() took 0.6 s).
    const ChannelMatrix& m = clip.motion.values;
    std::uint32_t bad = 0;
    for (Eigen::Index i = 0; i < m.size(); ++i) {
        std::uint32_t bits;
        std::memcpy(&bits, m.data() + i, sizeof bits);
        bad |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
    }
    if (bad == 0)
        return;
    for (Eigen::Index f = 0; f < m.rows(); ++f)
        for (Eigen::Index c = 0; c < m.cols(); ++c)
            if (!std::isfinite(m(f, c)))
                throw AnalysisError(clip.name() + ": frame " + std::to_string(f) + ", channel "
                                    + std::to_string(c) + " is "
                                    + (std::isnan(m(f, c)) ? "NaN" : "infinite")
                                    + ": every channel value must be a finite number");
}

void requireFrameTime(const std::string& clip, double dt)
{
    if (!(dt >= kMinFrameTime && dt <= kMaxFrameTime)) {
        std::ostringstream s;
        s << clip << ": frame time " << dt
          << " s is outside 0.0001–10 s (10,000 to 0.1 fps); give the rate with fps=";
        throw AnalysisError(s.str());
    }
}

// Lead-in/out (METHOD.md, "What real clips do"): detected or forced, reported as warnings.
LeadTrim chooseTrim(const Eigen::MatrixXd& series, const Params& p, double dt, int frames,
                    Warnings& warnings)
{
    LeadTrim trim{p.leadIn, p.leadOut};
    if (p.leadIn < 0 || p.leadOut < 0) {
        const LeadTrim detected = detectLeadTrim(series, dt);
        trim.leadIn = p.leadIn < 0 ? detected.leadIn : p.leadIn;
        trim.leadOut = p.leadOut < 0 ? detected.leadOut : p.leadOut;
    }
    if (trim.leadIn + trim.leadOut > frames - 2) {
        warnings.push_back({"trim-ignored",
                            "lead-in/out of " + std::to_string(trim.leadIn + trim.leadOut)
                                + " frames would leave too few frames; nothing excluded",
                            0});
        trim = {};
    }
    if (trim.leadIn > 0)
        warnings.push_back({"leadin-excluded",
                            "excluded frames 0–" + std::to_string(trim.leadIn - 1)
                                + " (inserted rest pose" + (trim.leadIn > 1 ? " and blend" : "")
                                + "); frames keep the file's numbering",
                            0});
    if (trim.leadOut > 0)
        warnings.push_back({"leadout-excluded",
                            "excluded the last " + std::to_string(trim.leadOut)
                                + " frame(s) (rest pose at the end)",
                            0});
    return trim;
}

}  // namespace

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
    requireFrameTime(out.clip, dt);
    requireFinite(clip);
    out.warnings = clip.warnings;
    out.frameConvention =
        "0-based frame index of the file's motion rows; speed sample n (between used frames n and "
        "n+1) is reported as frame first_frame + n";

    // A marker clip's role hints (a recognised marker set) sit below the user's mapping.
    std::map<std::string, std::string> roleMap = clip.roleHints;
    for (const auto& [role, joint] : p.roleMap)
        roleMap[role] = joint;
    out.roles = findRoles(clip.skeleton, roleMap);
    if (!clip.roleHints.empty() && !out.roles.generic) {
        out.roles.scheme = clip.markerSet + " markers";
        for (int r = 0; r < kRoleCount; ++r)
            if (!p.roleMap.count(std::string(roleName(static_cast<Role>(r)))))
                out.roles.source[r] = RoleSource::Name;
        if (p.roleMap.empty())
            std::erase_if(out.roles.warnings, [](const Warning& w) { return w.code == "role-mapping"; });
    }
    if (!out.roles.generic)
        for (int j : out.roles.joints)
            out.roleJoints.push_back(clip.skeleton.names[j]);
    out.warnings.insert(out.warnings.end(), out.roles.warnings.begin(), out.roles.warnings.end());
    out.bodyHeight = restBodyHeight(clip.skeleton, out.roles);
    if (!(out.bodyHeight > 0) || !std::isfinite(out.bodyHeight))
        throw AnalysisError(out.clip + ": the rest pose has no height (head not above the feet)");

    checkpoint(0.0, "kinematics");
    // Step 1: principal joints in the pelvis frame / height (Eq. 1), for every frame of the file:
    // the lead-in test reads the same series.
    auto t = Clock::now();
    Eigen::MatrixXd series = principalJointSeries(clip, out.roles, 0, out.frames - 1,
                                                  p.heightNormalise ? out.bodyHeight : 0.0);
    if (!series.allFinite())
        throw AnalysisError(out.clip + ": the joint positions are not finite (skeleton offsets?)");
    out.timings.kinematics = msSince(t);

    const LeadTrim trim = chooseTrim(series, p, dt, out.frames, out.warnings);
    out.leadIn = trim.leadIn;
    out.leadOut = trim.leadOut;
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
    // Steps 2–4: low-pass, speed, candidates above the noise floor.
    t = Clock::now();
    out.speed = speedStream(series.middleRows(out.firstFrame, used), p.fc, dt, out.warnings);
    series = Eigen::MatrixXd();  // the hour-long case: free 48 × N doubles before the bank
    const double floor = noiseFloor(out.speed, p.heightNormalise ? 1.0 : out.bodyHeight);
    const std::vector<int> candidates = candidateSamples(out.speed, floor);
    const std::vector<double> hz = scaleList(p.fmax, p.fmin, p.rf);
    out.candidates.resize(candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c) {
        out.candidates[c].frame = candidates[c] + out.firstFrame;
        out.candidates[c].chain.reserve(hz.size());  // exact: doubling would waste half of ~60 MB
    }

    // Step 5: the filter bank.
    const std::span<const double> v(out.speed.data(), std::size_t(out.speed.size()));
    auto bankProgress = [&](double done) { checkpoint(0.2 + 0.6 * done, "filter bank"); };
    BankLevels bank = scaleLevels(v, hz, dt, floor, out.firstFrame, out.warnings, bankProgress);
    out.scales = std::move(bank.levels);
    out.timings.filter = msSince(t);

    // Steps 6–7: chains down the scales and intensities.
    checkpoint(0.8, "correspondence");
    t = Clock::now();
    const int bounded = buildChains(candidates, bank.samples, out.scales, out.candidates, dt);
    if (bounded > 0)
        out.warnings.push_back({"links-bounded",
                                "the correspondence across scales would have linked minima more "
                                "than a quarter period apart; the bound changed "
                                    + std::to_string(bounded) + " link(s)",
                                0});
    out.timings.matching = msSince(t);

    // Steps 8–9: Ward + Mojena; delete the cluster holding the lowest intensity.
    checkpoint(0.95, "clustering");
    t = Clock::now();
    out.clustering = selectKeyposes(out.candidates, p.k, out.warnings);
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
