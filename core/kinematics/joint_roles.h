// The 16 principal joints of the method (METHOD.md step 1), found from the skeleton's structure
// (hierarchy + rest pose); names tell left from right, break ties, and override the structure
// where a scheme names a limb as a chain of joints one bone apart; names that still disagree
// with the roles are warnings (docs/method.md, "Joint roles and non-human skeletons").
#pragma once

#include "core/kinematics/skeleton_structure.h"
#include "core/model/error.h"
#include "core/model/skeleton.h"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace keypose {

enum class Role : int {
    LShoulder, RShoulder, LElbow, RElbow, LWrist, RWrist, LFinger, RFinger,
    LKnee, RKnee, LAnkle, RAnkle, LToe, RToe, Neck, Head,
};
constexpr int kRoleCount = 16;
std::string_view roleName(Role r);        // "LShoulder", …
// Role from its name (also accepts "Pelvis" → -1 via `isPelvis`); false when unknown.
bool roleFromName(std::string_view name, Role& role, bool& isPelvis);

// How the joint of a role was chosen.
enum class RoleSource : std::uint8_t {
    Name,       // the naming scheme's joint, inside the limb the structure found
    Structure,  // the hierarchy and bone lengths alone
    StandIn,    // no such joint: a neighbour stands in (an End Site, the hand, the chest)
    User,       // a joint mapping (CLI --map / map.ROLE, the GUI, a remembered mapping)
};
std::string_view roleSourceName(RoleSource s);  // "name", "structure", "stand-in", "mapping"

struct RoleMap {
    // The naming scheme that settled ties ("cmu-cgspeed-mb", …), "by structure" when no names
    // were recognised, "generic" when the skeleton is not a human body.
    std::string scheme;
    std::array<int, kRoleCount> joints{};  // joint index per role; -1 in generic mode
    std::array<RoleSource, kRoleCount> source{};
    int pelvis = 0;  // the joint whose frame the positions are expressed in
    // Generic mode: the paper's joint set was not found; the series holds every joint relative
    // to the root, normalised by the rest-pose extent (docs/method.md).
    bool generic = false;
    // Joints whose positions make the pose vector: the 16 roles in role order, or in generic
    // mode every joint but the root.
    std::vector<int> featureJoints;
    UpAxis up;        // of the rest pose
    // Stand-ins, guessed sides, generic mode, the mapping used; names overriding the shape
    // (role-name-override) or disagreeing with a role (role-name-conflict), a head below the
    // hips (role-head-below-hips).
    Warnings warnings;

    bool isStandIn(Role r) const { return source[static_cast<int>(r)] == RoleSource::StandIn; }
};

// Finds the roles. `overrides` maps role names ("LFinger", "Pelvis") to joint names and wins.
// Never refuses a skeleton: one that is not a human body is mapped in generic mode. Throws
// AnalysisError only for an override naming an unknown role or joint.
RoleMap findRoles(const Skeleton& skeleton, const std::map<std::string, std::string>& overrides = {});

// Reads a mapping file: one "ROLE = JOINT" per line, '#' comments. Throws ParseError.
std::map<std::string, std::string> loadRoleMapping(const std::string& path);

}  // namespace keypose
