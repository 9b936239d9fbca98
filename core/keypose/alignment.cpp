#include "core/keypose/alignment.h"

#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/pose_features.h"
#include "core/model/error.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace keypose {

AlignedClip alignedClip(const Clip& clip, const RoleMap& roles, const std::vector<int>& frames)
{
    const int joints = clip.skeleton.jointCount();
    if (roles.generic || roles.pelvis < 0 || roles.pelvis >= joints
        || std::any_of(roles.joints.begin(), roles.joints.end(),
            [&](int j) { return j < 0 || j >= joints; }))
        throw ParseError(clip.path, 0, 0,
            "no human joint roles (a generic skeleton); clips are aligned by the poses of their "
            "16 principal joints");
    AlignedClip out;
    out.frameTime = clip.motion.frameTime;
    out.frameCount = clip.motion.frameCount();
    const double height = restBodyHeight(clip.skeleton, roles);
    Pose pose;
    for (int f : frames) {
        if (f < 0 || f >= out.frameCount)
            continue;
        computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
        out.frames.push_back(f);
        out.poses.push_back(poseDescriptor(pose, roles, height));
    }
    return out;
}

double TimeMap::toCommon(double t) const
{
    if (knots.empty())
        return t;
    if (t <= knots.front().first)
        return knots.front().second + (t - knots.front().first);
    if (t >= knots.back().first)
        return knots.back().second + (t - knots.back().first);
    const auto hi = std::upper_bound(knots.begin(), knots.end(), t,
        [](double v, const std::pair<double, double>& k) { return v < k.first; });
    const auto lo = hi - 1;
    const double u = (t - lo->first) / (hi->first - lo->first);
    return lo->second + u * (hi->second - lo->second);
}

double TimeMap::fromCommon(double c) const
{
    if (knots.empty())
        return c;
    if (c <= knots.front().second)
        return knots.front().first + (c - knots.front().second);
    if (c >= knots.back().second)
        return knots.back().first + (c - knots.back().second);
    const auto hi = std::upper_bound(knots.begin(), knots.end(), c,
        [](double v, const std::pair<double, double>& k) { return v < k.second; });
    const auto lo = hi - 1;
    const double u = (c - lo->second) / (hi->second - lo->second);
    return lo->first + u * (hi->first - lo->first);
}

// Needleman–Wunsch with a linear gap cost over a pose distance: D(i, j) = min(D(i−1, j−1) +
// cost(i, j), D(i−1, j) + g, D(i, j−1) + g). Unlike plain DTW no keypose is matched twice, so a
// clip with extra keyposes leaves them unmatched instead of piling them onto one partner.
std::vector<std::pair<int, int>> matchSequences(
    const std::vector<std::vector<double>>& cost, double gap, double* total)
{
    const int n = int(cost.size());
    const int m = n > 0 ? int(cost[0].size()) : 0;
    std::vector<double> d(size_t(n + 1) * size_t(m + 1));
    std::vector<unsigned char> step(d.size()); // 0 match, 1 skip i, 2 skip j
    const auto at = [m](int i, int j) { return size_t(i) * size_t(m + 1) + size_t(j); };
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= m; ++j) {
            if (i == 0 && j == 0) {
                d[at(0, 0)] = 0.0;
                continue;
            }
            double best = std::numeric_limits<double>::infinity();
            unsigned char how = 0;
            if (i > 0 && j > 0) {
                best = d[at(i - 1, j - 1)] + cost[size_t(i - 1)][size_t(j - 1)];
                how = 0;
            }
            if (i > 0 && d[at(i - 1, j)] + gap < best) {
                best = d[at(i - 1, j)] + gap;
                how = 1;
            }
            if (j > 0 && d[at(i, j - 1)] + gap < best) {
                best = d[at(i, j - 1)] + gap;
                how = 2;
            }
            d[at(i, j)] = best;
            step[at(i, j)] = how;
        }
    if (total)
        *total = d[at(n, m)];
    std::vector<std::pair<int, int>> pairs;
    for (int i = n, j = m; i > 0 || j > 0;) {
        const unsigned char how = step[at(i, j)];
        if (how == 0) {
            pairs.emplace_back(i - 1, j - 1);
            --i;
            --j;
        } else if (how == 1) {
            --i;
        } else {
            --j;
        }
    }
    std::reverse(pairs.begin(), pairs.end());
    return pairs;
}

namespace {

std::vector<std::vector<double>> costMatrix(
    const AlignedClip& a, const AlignedClip& b, bool mirror)
{
    std::vector<std::vector<double>> cost(a.poses.size(), std::vector<double>(b.poses.size()));
    for (size_t j = 0; j < b.poses.size(); ++j) {
        const Descriptor q = mirror ? mirrored(b.poses[j]) : b.poses[j];
        for (size_t i = 0; i < a.poses.size(); ++i)
            cost[i][j] = descriptorDistance(a.poses[i].data(), q.data());
    }
    return cost;
}

}  // namespace

Alignment alignClips(const std::vector<AlignedClip>& clips, const AlignOptions& options)
{
    Alignment out;
    if (clips.empty())
        return out;
    const size_t n = clips.size();
    const AlignedClip& ref = clips[0];
    out.maps.resize(n);
    out.mirrored.assign(n, false);
    // partner[c][i]: clip c's keypose index matched to the first clip's keypose i, or -1.
    std::vector<std::vector<int>> partner(n, std::vector<int>(ref.frames.size(), -1));
    std::vector<std::vector<bool>> used(n);
    for (size_t i = 0; i < ref.frames.size(); ++i)
        partner[0][i] = int(i);
    used[0].assign(ref.frames.size(), true);
    struct Row {
        double time;
        int order; // the first clip's rows before others at the same time
        std::vector<int> frames;
    };
    std::vector<Row> rows;
    for (size_t c = 1; c < n; ++c) {
        const AlignedClip& clip = clips[c];
        double plain = 0.0;
        auto cost = costMatrix(ref, clip, false);
        auto pairs = matchSequences(cost, options.gapCost, &plain);
        if (options.mirror) {
            double flipped = 0.0;
            auto costM = costMatrix(ref, clip, true);
            auto pairsM = matchSequences(costM, options.gapCost, &flipped);
            if (flipped < plain) {
                pairs = std::move(pairsM);
                cost = std::move(costM);
                out.mirrored[c] = true;
            }
        }
        used[c].assign(clip.frames.size(), false);
        TimeMap& map = out.maps[c];
        for (const auto& [i, j] : pairs) {
            partner[c][size_t(i)] = j;
            used[c][size_t(j)] = true;
            out.distances.push_back(cost[size_t(i)][size_t(j)]);
            map.knots.emplace_back(clip.frames[size_t(j)] * clip.frameTime,
                ref.frames[size_t(i)] * ref.frameTime);
        }
        out.matched += int(pairs.size());
    }
    // The first clip's keyposes, each with its partners.
    for (size_t i = 0; i < ref.frames.size(); ++i) {
        Row row { ref.frames[i] * ref.frameTime, 0, std::vector<int>(n, -1) };
        for (size_t c = 0; c < n; ++c)
            if (partner[c][i] >= 0)
                row.frames[c] = clips[c].frames[size_t(partner[c][i])];
        rows.push_back(std::move(row));
    }
    // Keyposes with no partner in the first clip, each a row of its own at its common time.
    for (size_t c = 1; c < n; ++c)
        for (size_t j = 0; j < clips[c].frames.size(); ++j)
            if (!used[c][j]) {
                Row row { out.maps[c].toCommon(clips[c].frames[j] * clips[c].frameTime), 1,
                    std::vector<int>(n, -1) };
                row.frames[c] = clips[c].frames[j];
                rows.push_back(std::move(row));
            }
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
        return a.time != b.time ? a.time < b.time : a.order < b.order;
    });
    for (Row& r : rows) {
        out.rowTimes.push_back(r.time);
        out.rows.push_back(std::move(r.frames));
    }
    if (!out.distances.empty())
        out.meanDistance = std::accumulate(out.distances.begin(), out.distances.end(), 0.0)
            / double(out.distances.size());
    return out;
}

}  // namespace keypose
