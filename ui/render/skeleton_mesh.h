// Geometry for drawing skeletons, built on the CPU with no GL calls: unit meshes, the ground
// grid, and per-pose instance arrays (bones, joints, shadow blobs) that the GL side uploads.
#pragma once

#include "core/kinematics/forward_kinematics.h"
#include "core/model/clip.h"

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace keypose::ui {

// What the renderer needs to know about a clip's space: size, floor, extent, travel.
// All three supported sources are Y up; only the unit differs (ASF units, Daz units, cm), so
// every size below is a fraction of `height`.
struct SceneMetrics {
    double height = 1.0;           // rest-pose height (feet to head top), file units
    double groundY = 0.0;          // lowest joint over the motion
    Eigen::AlignedBox3d bounds;    // every joint over the whole motion (sampled)
    Eigen::Vector3d travel{0, 0, 1};  // main horizontal direction of the root's path (unit)
    int trackJoint = 0;            // the joint that carries the world motion (follow-root)
    double gridSpacing = 1.0;      // minor grid step, a 1-2-5 number near 0.3 height
};

// Samples at most ~600 frames; a clip with no frames uses the rest pose.
SceneMetrics measureClip(const Clip& clip);

// Interleaved float arrays, one record per instance.
//   bones, joints: start xyz r, end xyz r, rgba  (12 floats; joints repeat the centre)
//   shadows:       ax az bx bz, radius strength   (6 floats)
struct InstanceBatch {
    std::vector<float> bones;
    std::vector<float> joints;
    std::vector<float> shadows;
    static constexpr int kMeshStride = 12;
    static constexpr int kShadowStride = 6;
    int boneCount() const { return static_cast<int>(bones.size()) / kMeshStride; }
    int jointCount() const { return static_cast<int>(joints.size()) / kMeshStride; }
    int shadowCount() const { return static_cast<int>(shadows.size()) / kShadowStride; }
    void clear();
};

// Position + normal per vertex (6 floats), triangles.
struct UnitMesh {
    std::vector<float> vertices;
    std::vector<std::uint32_t> indices;
};
UnitMesh unitSphere(int slices = 20, int stacks = 12);
// Cylinder along +Y from t = 0 to 1, radius 1, no caps (joint spheres close the ends).
UnitMesh unitCylinder(int slices = 18);

// Grid line vertices: x y z major (4 floats), GL_LINES pairs, on the floor around the motion.
std::vector<float> gridLines(const SceneMetrics& metrics);

struct PoseStyle {
    bool ghost = false;            // single tint instead of the left/right palette
    std::array<float, 4> tint{0.56f, 0.42f, 0.86f, 0.30f};
    bool shadow = true;            // add shadow blobs for this pose
};

enum class BodySide { Centre, Left, Right };
// From the joint name: CMU BVH ("LeftArm", "LHipJoint"), Daz ("lShldr"), ASF ("lhumerus"),
// Bandai Namco ("UpperArm_L").
BodySide sideOf(const std::string& name);

class SkeletonMeshBuilder {
public:
    SkeletonMeshBuilder() = default;
    SkeletonMeshBuilder(const Skeleton& skeleton, const SceneMetrics& metrics);

    // Appends one pose's bones, joints and (optionally) shadow blobs to `out`.
    void appendPose(const Pose& pose, const PoseStyle& style, InstanceBatch& out) const;

private:
    struct Bone {
        int parent = 0;
        int child = 0;
        float r0 = 0.f;
        float r1 = 0.f;
        std::array<float, 3> color{};
    };
    std::vector<Bone> m_bones;
    std::vector<float> m_jointRadius;           // 0 = not drawn
    std::vector<std::array<float, 3>> m_jointColor;
    double m_height = 1.0;
    double m_groundY = 0.0;
};

}  // namespace keypose::ui
