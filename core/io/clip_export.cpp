#include "core/io/clip_export.h"

#include "core/evaluation/reconstruction.h"
#include "core/formats/clip_writer.h"
#include "core/formats/reader_registry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>

namespace keypose {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

bool hasAxisFrame(const Skeleton& s, int j)
{
    return j < static_cast<int>(s.axes.size()) && !s.axes[j].isIdentity(0.0);
}

std::vector<Channel> rotationsOf(const std::vector<Channel>& channels)
{
    std::vector<Channel> out;
    for (Channel c : channels)
        if (isRotation(c))
            out.push_back(c);
    return out;
}

bool threeDistinct(const std::vector<Channel>& r)
{
    return r.size() == 3 && r[0] != r[1] && r[1] != r[2] && r[0] != r[2];
}

// How one joint's channels are written.
struct JointPlan {
    bool verbatim = true; // the source's channels, values copied from source rows
    std::vector<Channel> rotations; // the written rotation channels, file order
};

// a + 360° k nearest to `near` (degrees).
double unwrapNear(double a, double near)
{
    return a - 360.0 * std::round((a - near) / 360.0);
}

double wrap180(double a)
{
    return a - 360.0 * std::round(a / 360.0);
}

// Euler angles (degrees) of `q` for intrinsic rotations about axes a0, a1, a2 (distinct), in file
// order: q = R_a0(e0) R_a1(e1) R_a2(e2), as computePose composes channels. Of the two solutions
// (e and e0 + 180°, 180° − e1, e2 + 180°), the one nearest `previous` after unwrapping; without a
// previous frame, the one with the smaller angles in (−180°, 180°].
Eigen::Vector3d eulerNear(const Eigen::Quaterniond& q, const std::array<int, 3>& axes,
    const std::optional<Eigen::Vector3d>& previous)
{
    const Eigen::Vector3d e = q.toRotationMatrix().eulerAngles(axes[0], axes[1], axes[2])
        * kRadToDeg;
    const std::array<Eigen::Vector3d, 2> candidates
        = { e, Eigen::Vector3d(e[0] + 180.0, 180.0 - e[1], e[2] + 180.0) };
    Eigen::Vector3d best;
    double bestCost = HUGE_VAL;
    for (Eigen::Vector3d c : candidates) {
        double cost = 0.0;
        for (int k = 0; k < 3; ++k) {
            c[k] = previous ? unwrapNear(c[k], (*previous)[k]) : wrap180(c[k]);
            cost += std::abs(previous ? c[k] - (*previous)[k] : c[k]);
        }
        if (cost < bestCost) {
            bestCost = cost;
            best = c;
        }
    }
    return best;
}

void checkRange(const Clip& source, int first, int last)
{
    const int frames = source.motion.frameCount();
    if (frames == 0)
        throw std::invalid_argument("the clip has no frames");
    if (first < 0 || first >= frames || last < first || last >= frames)
        throw std::invalid_argument("frames " + std::to_string(first) + " to "
            + std::to_string(last) + ": expected FIRST ≤ LAST within 0 to "
            + std::to_string(frames - 1) + " (0-based frames, both included)");
}

int parseFrame(std::string_view text, std::string_view whole, const char* what)
{
    int v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size())
        throw std::invalid_argument("range '" + std::string(whole) + "': " + what
            + " is not a whole number ('" + std::string(text) + "')");
    return v;
}

} // namespace

FrameRange parseFrameRange(std::string_view text, int frameCount)
{
    const std::size_t colon = text.find(':');
    if (colon == std::string_view::npos)
        throw std::invalid_argument("range '" + std::string(text)
            + "': expected FIRST:LAST (0-based frames, both included)");
    FrameRange r;
    const std::string_view a = text.substr(0, colon), b = text.substr(colon + 1);
    r.first = a.empty() ? 0 : parseFrame(a, text, "FIRST");
    r.last = b.empty() ? frameCount - 1 : parseFrame(b, text, "LAST");
    if (r.first < 0 || r.last >= frameCount || r.first > r.last)
        throw std::invalid_argument("range '" + std::string(text)
            + "': expected FIRST ≤ LAST within 0:" + std::to_string(frameCount - 1)
            + " (0-based frames, both included; the clip has " + std::to_string(frameCount)
            + " frames)");
    return r;
}

Clip exportedClip(const Clip& source, const ExportOptions& options)
{
    const Skeleton& s = source.skeleton;
    const int n = s.jointCount();
    if (n == 0)
        throw std::invalid_argument("a BVH needs at least one joint");
    const int first = options.first;
    const int last = options.last < 0 ? source.motion.frameCount() - 1 : options.last;
    checkRange(source, first, last);
    std::vector<int> keys;
    for (int k : options.keyposes)
        if (k >= 0 && k < source.motion.frameCount())
            keys.push_back(k);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    if (options.motion != ExportMotion::Clip && keys.empty())
        throw std::invalid_argument("no keyposes to export as keyframes");

    // The written skeleton.
    Clip out;
    out.path = source.path;
    out.format = ClipFormat::Bvh;
    out.lengthUnitToMetres = source.lengthUnitToMetres;
    std::vector<JointPlan> plans(n);
    bool anyRewritten = false;
    for (int j = 0; j < n; ++j) {
        const std::vector<Channel>& ch = s.channels[j];
        JointPlan& plan = plans[j];
        plan.rotations = rotationsOf(ch);
        // Verbatim unless BVH cannot say the rotation in these channels: an axis frame (ASF:
        // C · M · Cᵀ), or a slerped rotation that needs three axes where the joint has one pair
        // or a repeated axis (one axis stays one axis under slerp).
        const bool interpolated = options.motion == ExportMotion::Keyframes;
        plan.verbatim = s.endSite[j] || plan.rotations.empty()
            || (!hasAxisFrame(s, j)
                && (!interpolated || plan.rotations.size() == 1 || threeDistinct(plan.rotations)));
        std::vector<Channel> written = ch;
        if (!plan.verbatim) {
            anyRewritten = true;
            written.clear();
            for (Channel c : ch)
                if (!isRotation(c))
                    written.push_back(c);
            plan.rotations = { Channel::Zrotation, Channel::Yrotation, Channel::Xrotation };
            written.insert(written.end(), plan.rotations.begin(), plan.rotations.end());
        }
        out.skeleton.addJoint(s.names[j], s.parents[j], s.offsets[j], written, s.endSite[j]);
    }
    const Skeleton& w = out.skeleton;
    const int frames = last - first + 1;
    out.motion.frameTime = source.motion.frameTime;
    out.motion.values.resize(frames, w.channelCount());

    // Per joint, the previous frame's written rotation angles (continuity of the Euler angles).
    std::vector<std::optional<Eigen::Vector3d>> previous(n);
    auto writeRotation = [&](int j, const Eigen::Quaterniond& q, float* v) {
        const JointPlan& plan = plans[j];
        // v points at the joint's first rotation column in the written row; rotations are
        // consecutive in a rewritten joint, and in a verbatim one they are found by index.
        std::array<int, 3> axes{};
        for (std::size_t k = 0; k < plan.rotations.size() && k < 3; ++k)
            axes[k] = axisOf(plan.rotations[k]);
        if (plan.rotations.size() == 1) {
            const int a = axes[0];
            double deg = 2.0 * std::atan2(q.vec()[a], q.w()) * kRadToDeg;
            deg = previous[j] ? unwrapNear(deg, (*previous[j])[0]) : wrap180(deg);
            previous[j] = Eigen::Vector3d(deg, 0, 0);
            v[0] = static_cast<float>(deg);
            return;
        }
        const Eigen::Vector3d e = eulerNear(q, axes, previous[j]);
        previous[j] = e;
        for (int k = 0; k < 3; ++k)
            v[k] = static_cast<float>(e[k]);
    };
    // Writes one joint's channels from a local state (rotation, translation).
    std::vector<float> rotationValues(3);
    auto writeLocal = [&](int j, const LocalPose& local, float* row) {
        const std::vector<Channel>& ch = w.channels[j];
        if (ch.empty())
            return;
        float* v = row + w.firstChannel[j];
        const bool hasRotation = !plans[j].rotations.empty();
        if (hasRotation)
            writeRotation(j, local.rotations[j], rotationValues.data());
        std::size_t r = 0;
        for (std::size_t c = 0; c < ch.size(); ++c)
            v[c] = isRotation(ch[c]) ? rotationValues[r++]
                                     : static_cast<float>(local.translations[j][axisOf(ch[c])]);
    };
    // Writes a frame that is the source's row `row` (verbatim joints copied).
    LocalPose sourceLocal;
    auto writeSourceRow = [&](int sourceRow, float* row) {
        const float* src
            = source.motion.values.data() + Eigen::Index(sourceRow) * source.motion.values.cols();
        if (anyRewritten)
            sourceLocal = localPose(source, sourceRow);
        for (int j = 0; j < n; ++j) {
            if (s.channels[j].empty())
                continue;
            if (!plans[j].verbatim) {
                writeLocal(j, sourceLocal, row);
                continue;
            }
            float* v = row + w.firstChannel[j];
            const float* from = src + s.firstChannel[j];
            std::copy(from, from + s.channels[j].size(), v);
            // The Euler continuity of later, rebuilt frames follows the copied angles.
            if (plans[j].rotations.size() == 1 || threeDistinct(plans[j].rotations)) {
                Eigen::Vector3d e = Eigen::Vector3d::Zero();
                int r = 0;
                for (std::size_t c = 0; c < s.channels[j].size(); ++c)
                    if (isRotation(s.channels[j][c]))
                        e[r++] = from[c];
                previous[j] = e;
            }
        }
    };
    auto report = [&](int done) {
        if (options.progress && (done % 256 == 0 || done == frames)
            && !options.progress(done, frames))
            throw ExportCancelled();
    };

    report(0); // before any work: a cancel asked before the export ran is seen here
    switch (options.motion) {
    case ExportMotion::Clip:
        for (int f = first; f <= last; ++f) {
            writeSourceRow(f, out.motion.values.row(f - first).data());
            report(f - first + 1);
        }
        break;
    case ExportMotion::Hold: {
        // Each keypose until the next; before the first keypose, the first (no extrapolation).
        std::size_t next = 0;
        for (int f = first; f <= last; ++f) {
            while (next < keys.size() && keys[next] <= f)
                ++next;
            writeSourceRow(next == 0 ? keys.front() : keys[next - 1],
                out.motion.values.row(f - first).data());
            report(f - first + 1);
        }
        break;
    }
    case ExportMotion::Keyframes:
        rebuildLocal(source, keys, first, last, [&](int f, int keypose, const LocalPose& local) {
            float* row = out.motion.values.row(f - first).data();
            if (keypose >= 0) {
                writeSourceRow(keypose, row); // at (or held from) a keypose: its frame exactly
            } else {
                for (int j = 0; j < n; ++j)
                    writeLocal(j, local, row);
            }
            report(f - first + 1);
        });
        break;
    }
    return out;
}

std::string exportBvhText(const Clip& source, const ExportOptions& options)
{
    return bvhText(exportedClip(source, options), options.decimals);
}

void exportBvh(const Clip& source, const std::string& outPath, const ExportOptions& options)
{
    namespace fs = std::filesystem;
    std::error_code ec;
    for (const std::string& input :
        { splitClipReference(source.path).first, source.skeletonPath }) {
        if (input.empty())
            continue;
        const bool same = fs::exists(outPath, ec) ? fs::equivalent(input, outPath, ec)
                                                  : fs::weakly_canonical(input, ec)
                == fs::weakly_canonical(outPath, ec);
        if (same)
            throw std::invalid_argument(outPath + ": is the clip's own file; refusing to overwrite "
                                                  "the input");
    }
    if (fs::is_directory(outPath, ec))
        throw std::runtime_error(outPath + ": is a folder; expected a file name");
    const std::string text = exportBvhText(source, options);
    writeFileAtomically(outPath, text);
}

} // namespace keypose
