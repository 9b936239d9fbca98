// Geometry for drawing skeletons, built on the CPU with no GL calls: unit meshes, the ground
// grid, and per-pose instance arrays (bones, joints, shadow blobs) that the GL side uploads.
#pragma once

#include "core/kinematics/forward_kinematics.h"
#include "core/model/clip.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace keypose::ui {

// What the renderer needs to know about a clip's space: size, floor, extent, travel.
// All three supported sources are Y up; only the unit differs (ASF units, Daz units, cm), so
// every size below is a fraction of `height`.
struct SceneMetrics {
    double height = 1.0; // rest-pose height (feet to head top), file units
    double groundY = 0.0; // lowest joint over the motion
    Eigen::AlignedBox3d bounds; // every joint over the whole motion (sampled)
    Eigen::Vector3d travel { 0, 0, 1 }; // main horizontal direction of the root's path (unit)
    int trackJoint = 0; // the joint that carries the world motion (follow-root)
    double gridSpacing = 1.0; // minor grid step, a 1-2-5 number near 0.3 height
};

// Samples at most ~600 frames; a clip with no frames uses the rest pose.
SceneMetrics measureClip(const Clip& clip);

// One pose (or many) as ready-to-draw triangle lists. Batched on the CPU rather than instanced
// on the GPU: Mesa's llvmpipe pays ~0.2-0.8 ms per instance, which made 25 ghosts cost 1.4 s a
// frame at 1600x1000; one batched draw of the same triangles takes a few ms.
//   vertices: position xyz, normal xyz, rgba         (kVertexStride floats)
//   shadowVertices: ground xz, segment ax az bx bz, radius, strength (kShadowStride floats)
struct InstanceBatch {
    std::vector<float> vertices;
    std::vector<std::uint32_t> indices;
    std::vector<float> shadowVertices;
    std::vector<std::uint32_t> shadowIndices;
    static constexpr int kVertexStride = 10;
    static constexpr int kShadowStride = 8;
    int boneCount = 0; // bones appended
    int jointCount = 0; // joint spheres appended (the head included)
    int shadowCount = 0; // shadow blobs appended
    // Bumped by whoever refills a batch that is drawn many times (ghosts), so the renderer
    // re-uploads it only when it changed. clear() leaves it alone.
    std::uint64_t generation = 0;
    int vertexCount() const { return static_cast<int>(vertices.size()) / kVertexStride; }
    void clear();
};

// Position + normal per vertex (6 floats), triangles; the unit shapes bones and joints are made of.
struct UnitMesh {
    std::vector<float> vertices;
    std::vector<std::uint32_t> indices;
};
UnitMesh unitSphere(int slices = 16, int stacks = 10);
// Cylinder along +Y from t = 0 to 1, radius 1, no caps (joint spheres close the ends).
UnitMesh unitCylinder(int slices = 14);

// Grid line vertices: x y z major (4 floats), GL_LINES pairs, on the floor around the motion.
std::vector<float> gridLines(const SceneMetrics& metrics);

struct PoseStyle {
    bool ghost = false; // single tint instead of the left/right palette
    std::array<float, 4> tint { 0.56f, 0.42f, 0.86f, 0.38f };
    bool shadow = true; // add shadow blobs for this pose
    // Low detail: 8-sided bones, no joint spheres but the head, no bones shorter than 6 % of
    // the height (fingers, eyes). For ghosts: a software
    // rasteriser (llvmpipe) draws ~1-2 M triangles/s, so 25 ghosts must stay near 20k triangles.
    bool lowDetail = false;
};

enum class BodySide { Centre, Left, Right };
// From the joint name: CMU BVH ("LeftArm", "LHipJoint"), Daz ("lShldr"), ASF ("lhumerus"),
// Bandai Namco ("UpperArm_L").
BodySide sideOf(const std::string& name);

class SkeletonMeshBuilder {
public:
    SkeletonMeshBuilder() = default;
    SkeletonMeshBuilder(const Skeleton& skeleton, const SceneMetrics& metrics);

    // True when joint `j` is part of a drawn bone (false for Bandai Namco's floor-level
    // joint_Root, for instance): what camera fitting should look at.
    bool isDrawn(int j) const
    {
        return j >= 0 && j < static_cast<int>(m_drawn.size()) && m_drawn[j];
    }

    // Appends one pose's bones, joints and (optionally) shadow blobs to `out`.
    void appendPose(const Pose& pose, const PoseStyle& style, InstanceBatch& out) const;

private:
    void appendSphere(const UnitMesh& mesh, const Eigen::Vector3d& c, float r, const float* rgba,
        InstanceBatch& out) const;
    void appendBone(const UnitMesh& mesh, const Eigen::Vector3d& a, float ra,
        const Eigen::Vector3d& b, float rb, const float* rgba, InstanceBatch& out) const;
    void appendShadow(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
        double lift, InstanceBatch& out) const;

    UnitMesh m_sphere = unitSphere(12, 8);
    UnitMesh m_cylinder = unitCylinder(12);
    UnitMesh m_sphereLow = unitSphere(10, 6);
    UnitMesh m_cylinderLow = unitCylinder(8);
    struct Bone {
        int parent = 0;
        int child = 0;
        float r0 = 0.f;
        float r1 = 0.f;
        bool small = false; // finger, eye, toe tip: left out of low-detail poses
        std::array<float, 3> color {};
    };
    std::vector<Bone> m_bones;
    std::vector<float> m_jointRadius; // 0 = not drawn
    std::vector<bool> m_drawn;
    std::vector<std::array<float, 3>> m_jointColor;
    double m_height = 1.0;
    double m_groundY = 0.0;
    int m_head = -1; // drawn as one sphere above the neck instead of its small bones
    int m_parentOfHead = 0;
    float m_headRadius = 0.f;
    std::array<float, 3> m_headColor {};
};

} // namespace keypose::ui
