// The 16 principal joints of the method (METHOD.md step 1), found from joint names.
#pragma once

#include "core/model/skeleton.h"

#include <array>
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

struct RoleMap {
    std::string scheme;                  // "cmu-cgspeed-mb", "cmu-cgspeed-daz", "cmu-asf", …
    std::array<int, kRoleCount> joints{};  // joint index per role
    int pelvis = 0;                      // the joint whose frame the positions are expressed in
    std::vector<std::string> notes;      // stand-ins used, e.g. "finger: Hand_L_End (no finger joint)"
};

// Recognises the naming scheme as a whole, then maps (the same name means different joints in
// different schemes). `overrides` maps role names ("LFinger", "Pelvis") to joint names and wins.
// Throws AnalysisError naming the missing roles and the closest scheme.
RoleMap findRoles(const Skeleton& skeleton, const std::map<std::string, std::string>& overrides = {});

// Reads a mapping file: one "ROLE = JOINT" per line, '#' comments. Throws ParseError.
std::map<std::string, std::string> loadRoleMapping(const std::string& path);

}  // namespace keypose
