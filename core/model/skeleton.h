// A skeleton as plain arrays: joints in depth-first order, every parent before its children.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace keypose {

enum class Channel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

inline bool isRotation(Channel c) { return c >= Channel::Xrotation; }
inline int axisOf(Channel c) { return static_cast<int>(c) % 3; }  // 0 = X, 1 = Y, 2 = Z
std::string_view channelName(Channel c);

struct Skeleton {
    std::vector<std::string> names;          // End Sites are named "<parent>_End"
    std::vector<int> parents;                // -1 for the root; parents[j] < j
    std::vector<Eigen::Vector3d> offsets;    // rest translation from the parent, file units
    std::vector<std::vector<Channel>> channels;  // per joint, in file order (may be empty)
    std::vector<int> firstChannel;           // column of the joint's first channel in Motion
    std::vector<bool> endSite;               // true for BVH End Site / ASF bone tip
    // Per-joint fixed axis rotation C (ASF "axis"); the local rotation is C·M·Cᵀ where M is
    // built from the channels. Identity for BVH.
    std::vector<Eigen::Matrix3d> axes;

    int jointCount() const { return static_cast<int>(names.size()); }
    int channelCount() const;
    // Index of the joint with this exact name, or -1.
    int find(std::string_view name) const;
    // Appends a joint and returns its index; channels get consecutive columns.
    int addJoint(std::string name, int parent, const Eigen::Vector3d& offset,
                 std::vector<Channel> jointChannels, bool isEndSite = false);
};

}  // namespace keypose
