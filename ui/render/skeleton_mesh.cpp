#include "ui/render/skeleton_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <string>

namespace keypose::ui {

namespace {

constexpr float kPi = 3.14159265358979f;

// Colour-blind-safe pair (blue / orange) for left / right, a slate grey for the trunk.
constexpr std::array<float, 3> kLeftColor{0.23f, 0.50f, 0.82f};
constexpr std::array<float, 3> kRightColor{0.93f, 0.55f, 0.18f};
constexpr std::array<float, 3> kCentreColor{0.60f, 0.64f, 0.71f};

std::string lower(std::string s)
{
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool contains(const std::string& haystack, const char* needle)
{
    return haystack.find(needle) != std::string::npos;
}

std::array<float, 3> lighten(const std::array<float, 3>& c, float amount)
{
    return {c[0] + (1.f - c[0]) * amount, c[1] + (1.f - c[1]) * amount,
            c[2] + (1.f - c[2]) * amount};
}

std::array<float, 3> colorOf(BodySide side)
{
    switch (side) {
    case BodySide::Left: return kLeftColor;
    case BodySide::Right: return kRightColor;
    case BodySide::Centre: break;
    }
    return kCentreColor;
}

double niceStep(double x)
{
    if (!(x > 0.0) || !std::isfinite(x))
        return 1.0;
    const double p = std::pow(10.0, std::floor(std::log10(x)));
    const double m = x / p;
    return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

void push(std::vector<float>& v, const Eigen::Vector3d& p, float r)
{
    v.push_back(static_cast<float>(p.x()));
    v.push_back(static_cast<float>(p.y()));
    v.push_back(static_cast<float>(p.z()));
    v.push_back(r);
}

}  // namespace

void InstanceBatch::clear()
{
    bones.clear();
    joints.clear();
    shadows.clear();
}

BodySide sideOf(const std::string& name)
{
    const std::string l = lower(name);
    if (contains(l, "left"))
        return BodySide::Left;
    if (contains(l, "right"))
        return BodySide::Right;
    const auto n = name.size();
    if (n >= 2) {
        if (l.compare(n - 2, 2, "_l") == 0 || l.compare(0, 2, "l_") == 0)
            return BodySide::Left;
        if (l.compare(n - 2, 2, "_r") == 0 || l.compare(0, 2, "r_") == 0)
            return BodySide::Right;
        // "LHipJoint", "lShldr": side letter then an upper-case word.
        if (std::isupper(static_cast<unsigned char>(name[1]))) {
            if (name[0] == 'l' || name[0] == 'L')
                return BodySide::Left;
            if (name[0] == 'r' || name[0] == 'R')
                return BodySide::Right;
        }
    }
    // CMU ASF bones: side letter + a known part ("lhumerus"), not "lowerback".
    static const std::set<std::string> kParts = {"hipjoint", "femur", "tibia",   "foot",
                                                 "toes",     "clavicle", "humerus", "radius",
                                                 "wrist",    "hand",  "fingers", "thumb"};
    if (n >= 2 && (l[0] == 'l' || l[0] == 'r') && kParts.count(l.substr(1)))
        return l[0] == 'l' ? BodySide::Left : BodySide::Right;
    return BodySide::Centre;
}

SceneMetrics measureClip(const Clip& clip)
{
    SceneMetrics m;
    const Skeleton& s = clip.skeleton;
    const int joints = s.jointCount();
    if (joints == 0) {
        m.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, 0, -0.5), Eigen::Vector3d(0.5, 1, 0.5));
        return m;
    }
    const Pose rest = restPose(s);
    double minY = rest.positions[0].y();
    double maxY = minY;
    for (const auto& p : rest.positions) {
        minY = std::min(minY, p.y());
        maxY = std::max(maxY, p.y());
    }
    m.height = maxY - minY;

    const int frames = clip.motion.frameCount();
    const int step = std::max(1, frames / 600);
    Pose pose;
    std::vector<Eigen::Vector3d> firstPos;
    std::vector<double> travel(std::min(joints, 3), 0.0);
    std::vector<Eigen::Vector2d> rootPath;
    bool any = false;
    double ground = 0.0;
    for (int f = 0; f < frames; f += step) {
        computePose(s, clip.motion.values.row(f).data(), pose);
        double frameMin = pose.positions[0].y();
        for (const auto& p : pose.positions) {
            if (!p.allFinite())
                continue;
            m.bounds.extend(p);
            frameMin = std::min(frameMin, p.y());
        }
        ground = any ? std::min(ground, frameMin) : frameMin;
        if (firstPos.empty())
            firstPos = pose.positions;
        for (int j = 0; j < static_cast<int>(travel.size()); ++j)
            travel[j] = std::max(travel[j], (pose.positions[j] - firstPos[j]).norm());
        rootPath.emplace_back(pose.positions[0].x(), pose.positions[0].z());
        any = true;
    }
    if (!any) {
        for (const auto& p : rest.positions)
            m.bounds.extend(p);
        ground = minY;
    }
    // The joint that carries the world motion: Bandai Namco keeps joint_Root at the origin
    // and moves Hips, CMU moves the root itself.
    m.trackJoint = static_cast<int>(std::max_element(travel.begin(), travel.end()) - travel.begin());
    if (!(m.height > 0.0) || !std::isfinite(m.height))
        m.height = std::max(m.bounds.sizes().y(), 1e-3);
    m.groundY = ground;

    // Travel direction: principal axis of the tracked joint's horizontal path.
    rootPath.clear();
    for (int f = 0; f < frames; f += step) {
        computePose(s, clip.motion.values.row(f).data(), pose);
        rootPath.emplace_back(pose.positions[m.trackJoint].x(), pose.positions[m.trackJoint].z());
    }
    if (rootPath.size() >= 2) {
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (const auto& p : rootPath)
            mean += p;
        mean /= static_cast<double>(rootPath.size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (const auto& p : rootPath)
            cov += (p - mean) * (p - mean).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
        Eigen::Vector2d axis = eig.eigenvectors().col(1);
        if (eig.eigenvalues()(1) > 1e-6 * m.height * m.height) {
            // Point it the way the clip goes, so the side view shows it walking left to right.
            if (axis.dot(rootPath.back() - rootPath.front()) < 0)
                axis = -axis;
            m.travel = Eigen::Vector3d(axis.x(), 0.0, axis.y()).normalized();
        }
    }
    m.gridSpacing = niceStep(0.3 * m.height);
    return m;
}

UnitMesh unitSphere(int slices, int stacks)
{
    UnitMesh mesh;
    for (int i = 0; i <= stacks; ++i) {
        const float phi = kPi * i / stacks;
        for (int j = 0; j <= slices; ++j) {
            const float theta = 2.f * kPi * j / slices;
            const float x = std::sin(phi) * std::cos(theta);
            const float y = std::cos(phi);
            const float z = std::sin(phi) * std::sin(theta);
            mesh.vertices.insert(mesh.vertices.end(), {x, y, z, x, y, z});
        }
    }
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            const std::uint32_t a = i * (slices + 1) + j;
            const std::uint32_t b = a + slices + 1;
            mesh.indices.insert(mesh.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
    return mesh;
}

UnitMesh unitCylinder(int slices)
{
    UnitMesh mesh;
    for (int ring = 0; ring <= 1; ++ring)
        for (int j = 0; j <= slices; ++j) {
            const float theta = 2.f * kPi * j / slices;
            const float x = std::cos(theta);
            const float z = std::sin(theta);
            mesh.vertices.insert(mesh.vertices.end(), {x, float(ring), z, x, 0.f, z});
        }
    for (int j = 0; j < slices; ++j) {
        const std::uint32_t a = j;
        const std::uint32_t b = j + slices + 1;
        mesh.indices.insert(mesh.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
    return mesh;
}

std::vector<float> gridLines(const SceneMetrics& metrics)
{
    std::vector<float> out;
    const double step = metrics.gridSpacing;
    const double margin = 1.5 * metrics.height;
    Eigen::Vector3d lo = metrics.bounds.isEmpty() ? Eigen::Vector3d(-1, 0, -1) : metrics.bounds.min();
    Eigen::Vector3d hi = metrics.bounds.isEmpty() ? Eigen::Vector3d(1, 0, 1) : metrics.bounds.max();
    // Whole major cells (5 steps) so the major lines frame the floor.
    const double major = 5.0 * step;
    const auto lowIndex = [&](double v) { return std::floor((v - margin) / major) * 5.0; };
    const auto highIndex = [&](double v) { return std::ceil((v + margin) / major) * 5.0; };
    double x0 = lowIndex(lo.x()), x1 = highIndex(hi.x());
    double z0 = lowIndex(lo.z()), z1 = highIndex(hi.z());
    // Cap the line count for clips that travel far (a few hundred lines per axis).
    constexpr double kMaxLines = 400;
    x1 = std::min(x1, x0 + kMaxLines);
    z1 = std::min(z1, z0 + kMaxLines);
    const float y = static_cast<float>(metrics.groundY);
    for (double i = x0; i <= x1; i += 1.0) {
        const float isMajor = std::fmod(std::abs(i), 5.0) < 0.5 ? 1.f : 0.f;
        out.insert(out.end(), {float(i * step), y, float(z0 * step), isMajor, float(i * step), y,
                               float(z1 * step), isMajor});
    }
    for (double k = z0; k <= z1; k += 1.0) {
        const float isMajor = std::fmod(std::abs(k), 5.0) < 0.5 ? 1.f : 0.f;
        out.insert(out.end(), {float(x0 * step), y, float(k * step), isMajor, float(x1 * step), y,
                               float(k * step), isMajor});
    }
    return out;
}

SkeletonMeshBuilder::SkeletonMeshBuilder(const Skeleton& skeleton, const SceneMetrics& metrics)
    : m_height(metrics.height)
    , m_groundY(metrics.groundY)
{
    const int n = skeleton.jointCount();
    const Pose rest = restPose(skeleton);
    const float h = static_cast<float>(metrics.height);
    m_jointRadius.assign(n, 0.f);
    m_jointColor.resize(n);
    std::vector<bool> drawn(n, false);
    for (int j = 0; j < n; ++j)
        m_jointColor[j] = lighten(colorOf(sideOf(skeleton.names[j])), 0.35f);
    for (int j = 0; j < n; ++j) {
        const int p = skeleton.parents[j];
        if (p < 0)
            continue;
        const double len = (rest.positions[j] - rest.positions[p]).norm();
        // Zero-length links (CMU's LHipJoint) and links longer than a limb (Bandai Namco's
        // joint_Root -> Hips, from the floor origin) are not bones.
        if (len < 1e-4 * metrics.height || len > 0.45 * metrics.height)
            continue;
        Bone b;
        b.parent = p;
        b.child = j;
        const std::string name = lower(skeleton.names[p]);
        const bool head = contains(name, "head") && skeleton.endSite[j];
        float r = std::min(0.022f * h, 0.22f * static_cast<float>(len));
        b.r0 = r;
        b.r1 = 0.72f * r;
        if (head) {  // the head bone drawn as a fat capsule reads as a head
            b.r0 = b.r1 = std::min(0.055f * h, 0.45f * static_cast<float>(len));
        }
        const BodySide side = sideOf(skeleton.names[j]) != BodySide::Centre
                                  ? sideOf(skeleton.names[j])
                                  : sideOf(skeleton.names[p]);
        b.color = colorOf(side);
        m_bones.push_back(b);
        drawn[p] = drawn[j] = true;
        m_jointRadius[p] = std::max(m_jointRadius[p], 1.25f * b.r0);
        m_jointRadius[j] = std::max(m_jointRadius[j], head ? b.r1 : 1.25f * b.r1);
    }
    for (int j = 0; j < n; ++j)
        if (!drawn[j])
            m_jointRadius[j] = 0.f;
}

void SkeletonMeshBuilder::appendPose(const Pose& pose, const PoseStyle& style,
                                     InstanceBatch& out) const
{
    const auto& p = pose.positions;
    auto color = [&](const std::array<float, 3>& c, std::vector<float>& v) {
        if (style.ghost)
            v.insert(v.end(), style.tint.begin(), style.tint.end());
        else
            v.insert(v.end(), {c[0], c[1], c[2], 1.f});
    };
    for (const Bone& b : m_bones) {
        if (b.child >= static_cast<int>(p.size()))
            continue;
        push(out.bones, p[b.parent], b.r0);
        push(out.bones, p[b.child], b.r1);
        color(b.color, out.bones);
        if (style.shadow) {
            // Blobs fade as the bone rises: a contact shadow, strongest near the floor.
            const double lift = 0.5 * (p[b.parent].y() + p[b.child].y()) - m_groundY;
            const float strength =
                static_cast<float>(0.20 * std::exp(-std::max(lift, 0.0) / (0.45 * m_height)));
            out.shadows.insert(out.shadows.end(),
                               {float(p[b.parent].x()), float(p[b.parent].z()),
                                float(p[b.child].x()), float(p[b.child].z()),
                                float(0.05 * m_height + 0.08 * std::max(lift, 0.0)), strength});
        }
    }
    for (int j = 0; j < static_cast<int>(m_jointRadius.size()) && j < static_cast<int>(p.size());
         ++j) {
        if (m_jointRadius[j] <= 0.f)
            continue;
        push(out.joints, p[j], m_jointRadius[j]);
        push(out.joints, p[j], m_jointRadius[j]);
        color(m_jointColor[j], out.joints);
    }
}

}  // namespace keypose::ui
