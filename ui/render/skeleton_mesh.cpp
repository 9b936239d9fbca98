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
constexpr std::array<float, 3> kLeftColor { 0.23f, 0.50f, 0.82f };
constexpr std::array<float, 3> kRightColor { 0.93f, 0.55f, 0.18f };
constexpr std::array<float, 3> kCentreColor { 0.60f, 0.64f, 0.71f };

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
    return { c[0] + (1.f - c[0]) * amount, c[1] + (1.f - c[1]) * amount,
        c[2] + (1.f - c[2]) * amount };
}

std::array<float, 3> colorOf(BodySide side)
{
    switch (side) {
    case BodySide::Left:
        return kLeftColor;
    case BodySide::Right:
        return kRightColor;
    case BodySide::Centre:
        break;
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

} // namespace

void InstanceBatch::clear()
{
    vertices.clear();
    indices.clear();
    shadowVertices.clear();
    shadowIndices.clear();
    boneCount = jointCount = shadowCount = 0;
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
    static const std::set<std::string> kParts = { "hipjoint", "femur", "tibia", "foot", "toes",
        "clavicle", "humerus", "radius", "wrist", "hand", "fingers", "thumb" };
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
        m.bounds
            = Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, 0, -0.5), Eigen::Vector3d(0.5, 1, 0.5));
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
    std::vector<double> extents; // per-frame vertical extent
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
        double frameMax = frameMin;
        for (const auto& q : pose.positions)
            if (q.allFinite())
                frameMax = std::max(frameMax, q.y());
        extents.push_back(frameMax - frameMin);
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
    // The root unless it barely moves while a near child travels.
    const double farthest = *std::max_element(travel.begin(), travel.end());
    m.trackJoint = 0;
    if (travel[0] < 0.1 * farthest)
        m.trackJoint
            = static_cast<int>(std::max_element(travel.begin(), travel.end()) - travel.begin());
    // A rest pose is not always standing (Bandai Namco's has every bone along local X), so
    // the size is also taken from the motion: the 90th percentile of the per-frame vertical
    // extent, which is the standing height for most clips.
    if (!extents.empty()) {
        auto k = extents.begin() + static_cast<std::ptrdiff_t>(0.9 * (extents.size() - 1));
        std::nth_element(extents.begin(), k, extents.end());
        if (std::isfinite(*k))
            m.height = std::isfinite(m.height) ? std::max(m.height, *k) : *k;
    }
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
            mesh.vertices.insert(mesh.vertices.end(), { x, y, z, x, y, z });
        }
    }
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            const std::uint32_t a = i * (slices + 1) + j;
            const std::uint32_t b = a + slices + 1;
            mesh.indices.insert(mesh.indices.end(), { a, b, a + 1, a + 1, b, b + 1 });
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
            mesh.vertices.insert(mesh.vertices.end(), { x, float(ring), z, x, 0.f, z });
        }
    for (int j = 0; j < slices; ++j) {
        const std::uint32_t a = j;
        const std::uint32_t b = j + slices + 1;
        mesh.indices.insert(mesh.indices.end(), { a, b, a + 1, a + 1, b, b + 1 });
    }
    return mesh;
}

std::vector<float> gridLines(const SceneMetrics& metrics)
{
    std::vector<float> out;
    const double step = metrics.gridSpacing;
    const double margin = 1.5 * metrics.height;
    Eigen::Vector3d lo
        = metrics.bounds.isEmpty() ? Eigen::Vector3d(-1, 0, -1) : metrics.bounds.min();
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
        out.insert(out.end(),
            { float(i * step), y, float(z0 * step), isMajor, float(i * step), y, float(z1 * step),
                isMajor });
    }
    for (double k = z0; k <= z1; k += 1.0) {
        const float isMajor = std::fmod(std::abs(k), 5.0) < 0.5 ? 1.f : 0.f;
        out.insert(out.end(),
            { float(x0 * step), y, float(k * step), isMajor, float(x1 * step), y, float(k * step),
                isMajor });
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
    // The head: "Head" (CMU BVH, Bandai Namco), "head" (Daz, ASF). Its children (eyes, end
    // site) are tiny bones that read badly; a sphere reads as a head at every scale.
    for (int j = 0; j < n && m_head < 0; ++j)
        if (lower(skeleton.names[j]) == "head" && skeleton.parents[j] >= 0)
            m_head = j;
    m_headRadius = 0.055f * h;
    if (m_head >= 0)
        m_parentOfHead = skeleton.parents[m_head];
    m_headColor = lighten(kCentreColor, 0.15f);
    for (int j = 0; j < n; ++j) {
        const int p = skeleton.parents[j];
        if (p < 0 || (m_head >= 0 && p == m_head))
            continue;
        const double len = (rest.positions[j] - rest.positions[p]).norm();
        // Zero-length links (CMU's LHipJoint) and links longer than a limb (Bandai Namco's
        // joint_Root -> Hips, from the floor origin) are not bones.
        if (len < 1e-4 * metrics.height || len > 0.45 * metrics.height)
            continue;
        Bone b;
        b.parent = p;
        b.child = j;
        b.small = len < 0.06 * metrics.height;
        const float r = std::min(0.022f * h, 0.22f * static_cast<float>(len));
        b.r0 = r;
        b.r1 = 0.72f * r;
        const BodySide side = sideOf(skeleton.names[j]) != BodySide::Centre
            ? sideOf(skeleton.names[j])
            : sideOf(skeleton.names[p]);
        b.color = colorOf(side);
        m_bones.push_back(b);
        drawn[p] = drawn[j] = true;
        m_jointRadius[p] = std::max(m_jointRadius[p], 1.25f * b.r0);
        m_jointRadius[j] = std::max(m_jointRadius[j], 1.25f * b.r1);
    }
    for (int j = 0; j < n; ++j)
        if (!drawn[j])
            m_jointRadius[j] = 0.f;
    m_drawn = drawn;
    if (m_head >= 0)
        m_jointRadius[m_head] = 0.f; // replaced by the head sphere
}

void SkeletonMeshBuilder::appendSphere(const UnitMesh& mesh, const Eigen::Vector3d& c, float r,
    const float* rgba, InstanceBatch& out) const
{
    const auto base = static_cast<std::uint32_t>(out.vertexCount());
    const auto& v = mesh.vertices;
    for (std::size_t k = 0; k < v.size(); k += 6) {
        out.vertices.insert(out.vertices.end(),
            { float(c.x()) + r * v[k], float(c.y()) + r * v[k + 1], float(c.z()) + r * v[k + 2],
                v[k + 3], v[k + 4], v[k + 5], rgba[0], rgba[1], rgba[2], rgba[3] });
    }
    for (std::uint32_t i : mesh.indices)
        out.indices.push_back(base + i);
    ++out.jointCount;
}

void SkeletonMeshBuilder::appendBone(const UnitMesh& mesh, const Eigen::Vector3d& a, float ra,
    const Eigen::Vector3d& b, float rb, const float* rgba, InstanceBatch& out) const
{
    const Eigen::Vector3d axis = b - a;
    const double len = axis.norm();
    if (len < 1e-9)
        return;
    const Eigen::Vector3d dir = axis / len;
    // Any vector not parallel to the bone gives the cross-section basis.
    const Eigen::Vector3d helper
        = std::abs(dir.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d u = dir.cross(helper).normalized();
    const Eigen::Vector3d w = dir.cross(u);
    const double slope = (ra - rb) / len; // tapered: normals tilt toward the thin end
    const auto base = static_cast<std::uint32_t>(out.vertexCount());
    const auto& v = mesh.vertices;
    for (std::size_t k = 0; k < v.size(); k += 6) {
        const double t = v[k + 1];
        const Eigen::Vector3d radial = v[k] * u + v[k + 2] * w;
        const Eigen::Vector3d p = a + axis * t + (ra + (rb - ra) * t) * radial;
        const Eigen::Vector3d n = (radial + dir * slope).normalized();
        out.vertices.insert(out.vertices.end(),
            { float(p.x()), float(p.y()), float(p.z()), float(n.x()), float(n.y()), float(n.z()),
                rgba[0], rgba[1], rgba[2], rgba[3] });
    }
    for (std::uint32_t i : mesh.indices)
        out.indices.push_back(base + i);
    ++out.boneCount;
}

void SkeletonMeshBuilder::appendShadow(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
    double radius, double lift, InstanceBatch& out) const
{
    // Blobs fade as the body part rises: a contact shadow, strongest near the floor.
    const float strength
        = static_cast<float>(0.20 * std::exp(-std::max(lift, 0.0) / (0.45 * m_height)));
    const Eigen::Vector2d pa(a.x(), a.z()), pb(b.x(), b.z());
    const Eigen::Vector2d axis = pb - pa;
    const double len = axis.norm();
    const Eigen::Vector2d dir = len > 1e-9 ? Eigen::Vector2d(axis / len) : Eigen::Vector2d(1, 0);
    const Eigen::Vector2d side(-dir.y(), dir.x());
    const Eigen::Vector2d mid = 0.5 * (pa + pb);
    const auto base
        = static_cast<std::uint32_t>(out.shadowVertices.size() / InstanceBatch::kShadowStride);
    for (int corner = 0; corner < 4; ++corner) {
        const double cx = (corner & 1) ? 1.0 : -1.0;
        const double cy = (corner & 2) ? 1.0 : -1.0;
        const Eigen::Vector2d q = mid + dir * cx * (0.5 * len + radius) + side * cy * radius;
        out.shadowVertices.insert(out.shadowVertices.end(),
            { float(q.x()), float(q.y()), float(pa.x()), float(pa.y()), float(pb.x()),
                float(pb.y()), float(radius), strength });
    }
    out.shadowIndices.insert(
        out.shadowIndices.end(), { base, base + 1, base + 2, base + 2, base + 1, base + 3 });
    ++out.shadowCount;
}

void SkeletonMeshBuilder::appendPose(
    const Pose& pose, const PoseStyle& style, InstanceBatch& out) const
{
    const auto& p = pose.positions;
    const int count = static_cast<int>(p.size());
    auto rgba = [&](const std::array<float, 3>& c, float* o) {
        if (style.ghost)
            std::copy(style.tint.begin(), style.tint.end(), o);
        else
            o[0] = c[0], o[1] = c[1], o[2] = c[2], o[3] = 1.f;
    };
    float color[4];
    for (const Bone& b : m_bones) {
        if (style.lowDetail && b.small)
            continue;
        if (b.child >= count || !p[b.parent].allFinite() || !p[b.child].allFinite())
            continue;
        rgba(b.color, color);
        appendBone(style.lowDetail ? m_cylinderLow : m_cylinder, p[b.parent], b.r0, p[b.child],
            b.r1, color, out);
        if (style.shadow) {
            const double lift = 0.5 * (p[b.parent].y() + p[b.child].y()) - m_groundY;
            appendShadow(
                p[b.parent], p[b.child], 0.05 * m_height + 0.08 * std::max(lift, 0.0), lift, out);
        }
    }
    if (m_head >= 0 && m_head < count && p[m_head].allFinite()) {
        // Centred a little above the head joint, along the neck.
        Eigen::Vector3d up = p[m_head] - p[m_parentOfHead];
        up = up.norm() > 1e-9 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d c = p[m_head] + 0.8 * m_headRadius * up;
        rgba(m_headColor, color);
        appendSphere(style.lowDetail ? m_sphereLow : m_sphere, c, m_headRadius, color, out);
        if (style.shadow) {
            const double lift = c.y() - m_groundY;
            appendShadow(c, c, 0.06 * m_height + 0.08 * std::max(lift, 0.0), lift, out);
        }
    }
    for (int j = 0; j < static_cast<int>(m_jointRadius.size()) && j < count; ++j) {
        if (style.lowDetail || m_jointRadius[j] <= 0.f || !p[j].allFinite())
            continue;
        rgba(m_jointColor[j], color);
        // Small joints (fingers, toes) get the coarse sphere: they cover a few pixels.
        const UnitMesh& mesh = m_jointRadius[j] < 0.015f * m_height ? m_sphereLow : m_sphere;
        appendSphere(mesh, p[j], m_jointRadius[j], color, out);
    }
}

} // namespace keypose::ui
