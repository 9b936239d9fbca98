#include "core/formats/marker_clip.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

namespace keypose {
namespace {

using Vec = Eigen::Vector3d;
constexpr std::array<Channel, 3> kXyz
    = { Channel::Xposition, Channel::Yposition, Channel::Zposition };

double unitToMetres(const std::string& units)
{
    std::string u;
    for (char c : units)
        u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (u == "mm")
        return 0.001;
    if (u == "cm")
        return 0.01;
    if (u == "m")
        return 1.0;
    return 0.0;
}

} // namespace

const std::vector<MarkerRole>& plugInGaitRoles()
{
    // Order = Role order (joint_roles.h).
    static const std::vector<MarkerRole> table = {
        { "LShoulder", { "LSHO" } },
        { "RShoulder", { "RSHO" } },
        { "LElbow", { "LELB" } },
        { "RElbow", { "RELB" } },
        { "LWrist", { "LWRA", "LWRB" } },
        { "RWrist", { "RWRA", "RWRB" } },
        { "LFinger", { "LFIN" } },
        { "RFinger", { "RFIN" } },
        { "LKnee", { "LKNE" } },
        { "RKnee", { "RKNE" } },
        { "LAnkle", { "LANK" } },
        { "RAnkle", { "RANK" } },
        { "LToe", { "LTOE" } },
        { "RToe", { "RTOE" } },
        { "Neck", { "C7", "CLAV" } },
        { "Head", { "LFHD", "RFHD", "LBHD", "RBHD" } },
    };
    return table;
}

const std::vector<std::string>& plugInGaitPelvis()
{
    static const std::vector<std::string> markers = { "LASI", "RASI", "LPSI", "RPSI" };
    return markers;
}

std::string markerKey(const std::string& label)
{
    const auto colon = label.rfind(':');
    std::string key = colon == std::string::npos ? label : label.substr(colon + 1);
    for (char& c : key)
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return key;
}

std::vector<std::pair<int, int>> fillGaps(std::vector<float>& s, int maxLinearFrames)
{
    std::vector<std::pair<int, int>> runs;
    const int n = static_cast<int>(s.size());
    for (int f = 0; f < n;) {
        if (!std::isnan(s[std::size_t(f)])) {
            ++f;
            continue;
        }
        int e = f;
        while (e + 1 < n && std::isnan(s[std::size_t(e + 1)]))
            ++e;
        runs.push_back({ f, e });
        const bool before = f > 0, after = e + 1 < n;
        const int len = e - f + 1;
        for (int k = f; k <= e; ++k) {
            if (before && after && len <= maxLinearFrames) {
                const double t = double(k - f + 1) / double(len + 1);
                s[std::size_t(k)] = static_cast<float>(
                    (1 - t) * s[std::size_t(f - 1)] + t * s[std::size_t(e + 1)]);
            } else if (before) {
                s[std::size_t(k)] = s[std::size_t(f - 1)];
            } else if (after) {
                s[std::size_t(k)] = s[std::size_t(e + 1)];
            }
        }
        f = e + 1;
    }
    return runs;
}

Clip markerClip(const C3dData& d, const std::string& name)
{
    Clip clip;
    clip.path = name;
    clip.format = ClipFormat::C3d;
    clip.firstFrameNumber = d.firstFrame;
    clip.lengthUnitToMetres = unitToMetres(d.units);
    clip.warnings = d.warnings;
    const int frames = d.frames;
    const int maxLinear = static_cast<int>(std::floor(kLinearGapSeconds * d.rate + 1e-9));

    // Markers: points that are not model outputs and were seen at least once; gaps filled.
    std::vector<int> points;
    std::vector<std::vector<Vec>> pos; // per marker, per frame
    int unseen = 0, outputs = 0, gapRuns = 0, heldRuns = 0;
    long long gapFrames = 0;
    std::vector<std::vector<std::pair<int, int>>> markerGaps;
    for (int i = 0; i < d.points; ++i) {
        if (d.modelOutput[std::size_t(i)]) {
            ++outputs;
            continue;
        }
        bool seen = false;
        for (int f = 0; f < frames && !seen; ++f)
            seen = !d.isGap(f, i);
        if (!seen) {
            ++unseen;
            continue;
        }
        std::vector<Vec> p(static_cast<std::size_t>(frames));
        std::vector<std::pair<int, int>> runs;
        for (int a = 0; a < 3; ++a) {
            std::vector<float> s(static_cast<std::size_t>(frames));
            for (int f = 0; f < frames; ++f)
                s[std::size_t(f)] = d.xyz[(std::size_t(f) * d.points + std::size_t(i)) * 3 + a];
            runs = fillGaps(s, maxLinear); // the same runs on every axis (a gap is all three)
            for (int f = 0; f < frames; ++f)
                p[std::size_t(f)][a] = s[std::size_t(f)];
        }
        for (const auto& [a, b] : runs) {
            ++gapRuns;
            gapFrames += b - a + 1;
            if (!(a > 0 && b + 1 < frames && b - a + 1 <= maxLinear))
                ++heldRuns;
        }
        points.push_back(i);
        pos.push_back(std::move(p));
        markerGaps.push_back(std::move(runs));
    }
    if (points.empty())
        throw ParseError(name, 0, 0,
            "expected at least one marker with a position, found " + std::to_string(d.points)
                + " point(s), none seen in any of " + std::to_string(frames) + " frame(s)");
    if (unseen > 0)
        clip.warnings.push_back({ "c3d-unseen-markers",
            std::to_string(unseen) + " marker(s) have no position in any frame and were left out",
            0 });
    if (outputs > 0)
        clip.warnings.push_back({ "c3d-model-outputs",
            std::to_string(outputs)
                + " point(s) are model outputs (POINT:ANGLES, "
                  "FORCES, MOMENTS, POWERS, ...), not markers, and were left out",
            0 });

    // A known marker set: every marker the Plug-in Gait table names, found by its label.
    std::map<std::string, int> byKey; // marker key -> index into `points`
    for (std::size_t m = 0; m < points.size(); ++m)
        byKey.emplace(markerKey(d.labels[std::size_t(points[m])]), static_cast<int>(m));
    std::vector<std::string> missing;
    for (const auto& r : plugInGaitRoles())
        for (const auto& k : r.markers)
            if (!byKey.count(k))
                missing.push_back(k);
    for (const auto& k : plugInGaitPelvis())
        if (!byKey.count(k))
            missing.push_back(k);
    const bool known = missing.empty();

    // Centroid of the markers per frame (filled positions).
    std::vector<Vec> centroid(static_cast<std::size_t>(frames), Vec::Zero());
    for (int f = 0; f < frames; ++f) {
        for (const auto& p : pos)
            centroid[std::size_t(f)] += p[std::size_t(f)];
        centroid[std::size_t(f)] /= double(pos.size());
    }

    // Joint series: name, channels, world positions (and the pelvis rotation).
    struct Series {
        std::string name;
        std::vector<Vec> world;
    };
    std::vector<Series> joints;
    std::map<std::string, int> used;
    auto unique = [&](std::string n) {
        if (n.empty())
            n = "marker";
        const std::string base = n;
        for (int k = 2; used.count(n); ++k)
            n = base + "#" + std::to_string(k);
        used[n] = 1;
        return n;
    };
    for (std::size_t m = 0; m < points.size(); ++m)
        joints.push_back({ unique(d.labels[std::size_t(points[m])]), pos[m] });
    auto mean = [&](const std::vector<std::string>& keys) {
        std::vector<Vec> out(static_cast<std::size_t>(frames), Vec::Zero());
        for (const auto& k : keys)
            for (int f = 0; f < frames; ++f)
                out[std::size_t(f)]
                    += pos[std::size_t(byKey.at(k))][std::size_t(f)] / double(keys.size());
        return out;
    };
    std::vector<Eigen::Matrix3d> pelvisRot;
    std::vector<Vec> pelvisPos;
    if (known) {
        clip.markerSet = "plug-in-gait";
        for (const auto& r : plugInGaitRoles()) {
            if (r.markers.size() == 1) {
                clip.roleHints[r.role] = joints[std::size_t(byKey.at(r.markers[0]))].name;
                continue;
            }
            const std::string n = unique(r.role);
            joints.push_back({ n, mean(r.markers) });
            clip.roleHints[r.role] = n;
        }
        // The pelvis frame: origin the four markers' mean, X from LASI to RASI, Y forward
        // (PSIS mid to ASIS mid, made orthogonal to X), Z = X x Y.
        pelvisPos = mean(plugInGaitPelvis());
        const auto& L = pos[std::size_t(byKey.at("LASI"))];
        const auto& R = pos[std::size_t(byKey.at("RASI"))];
        const auto& LP = pos[std::size_t(byKey.at("LPSI"))];
        const auto& RP = pos[std::size_t(byKey.at("RPSI"))];
        pelvisRot.resize(std::size_t(frames), Eigen::Matrix3d::Identity());
        for (int f = 0; f < frames; ++f) {
            const std::size_t k = std::size_t(f);
            Vec x = R[k] - L[k];
            Vec y = 0.5 * (R[k] + L[k]) - 0.5 * (RP[k] + LP[k]);
            if (x.norm() <= 0)
                continue;
            x.normalize();
            y -= y.dot(x) * x;
            if (y.norm() <= 0)
                continue;
            y.normalize();
            pelvisRot[k].col(0) = x;
            pelvisRot[k].col(1) = y;
            pelvisRot[k].col(2) = x.cross(y);
        }
    } else {
        clip.warnings.push_back(
            {"c3d-generic-markers",
             "the marker labels are not a known set (Plug-in Gait needs "
                 + (missing.size() > 6 ? std::to_string(missing.size()) + " more markers"
                                       : [&] {
                                             std::string s;
                                             for (const auto& k : missing)
                                                 s += (s.empty() ? "" : " ") + k;
                                             return s;
                                         }())
                 + "): keyposes come from every marker relative to the markers' centroid",
             0});
    }

    // The skeleton and motion: root = centroid (absolute), children relative to it.
    const bool hasPelvis = known;
    const int n = static_cast<int>(joints.size());
    std::vector<Vec> rest(static_cast<std::size_t>(n), Vec::Zero());
    Vec restRoot = Vec::Zero();
    for (int f = 0; f < frames; ++f) {
        restRoot += centroid[std::size_t(f)] / double(frames);
        for (int j = 0; j < n; ++j)
            rest[std::size_t(j)]
                += (joints[std::size_t(j)].world[std::size_t(f)] - centroid[std::size_t(f)])
                / double(frames);
    }
    Skeleton& s = clip.skeleton;
    s.addJoint(unique("centroid"), -1, restRoot, { kXyz.begin(), kXyz.end() });
    for (int j = 0; j < n; ++j)
        s.addJoint(
            joints[std::size_t(j)].name, 0, rest[std::size_t(j)], { kXyz.begin(), kXyz.end() });
    int pelvisJoint = -1;
    Vec restPelvis = Vec::Zero();
    if (hasPelvis) {
        for (int f = 0; f < frames; ++f)
            restPelvis += (pelvisPos[std::size_t(f)] - centroid[std::size_t(f)]) / double(frames);
        // Z X Y intrinsic: R = Rz(a) Rx(b) Ry(c), as forward kinematics composes channels.
        pelvisJoint = s.addJoint(unique("Pelvis"), 0, restPelvis,
            { Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation,
                Channel::Xrotation, Channel::Yrotation });
        clip.roleHints["Pelvis"] = s.names[std::size_t(pelvisJoint)];
    }
    clip.motion.frameTime = 1.0 / d.rate;
    clip.motion.values.resize(frames, s.channelCount());
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    for (int f = 0; f < frames; ++f) {
        float* row = clip.motion.values.row(f).data();
        const Vec& c = centroid[std::size_t(f)];
        for (int a = 0; a < 3; ++a)
            row[a] = static_cast<float>(c[a]);
        for (int j = 0; j < n; ++j) {
            const Vec v = joints[std::size_t(j)].world[std::size_t(f)] - c;
            for (int a = 0; a < 3; ++a)
                row[3 + 3 * j + a] = static_cast<float>(v[a]);
        }
        if (hasPelvis) {
            float* p = row + s.firstChannel[std::size_t(pelvisJoint)];
            const Vec v = pelvisPos[std::size_t(f)] - c;
            const Vec e = pelvisRot[std::size_t(f)].eulerAngles(2, 0, 1) * kDeg;
            for (int a = 0; a < 3; ++a) {
                p[a] = static_cast<float>(v[a]);
                p[3 + a] = static_cast<float>(e[a]);
            }
        }
    }
    for (std::size_t m = 0; m < markerGaps.size(); ++m)
        for (const auto& [a, b] : markerGaps[m])
            clip.gaps.push_back({ static_cast<int>(m) + 1, a, b });
    if (gapRuns > 0)
        clip.warnings.push_back({ "c3d-gaps",
            std::to_string(gapRuns) + " gap(s) over " + std::to_string(gapFrames)
                + " marker-frame(s) where a marker was not seen; filled for analysis only: "
                  "linear over gaps up to "
                + std::to_string(maxLinear) + " frame(s) (0.25 s), " + std::to_string(heldRuns)
                + " longer or edge gap(s) hold the nearest seen position",
            0 });
    return clip;
}

} // namespace keypose
