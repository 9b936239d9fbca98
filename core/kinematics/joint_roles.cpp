#include "core/kinematics/joint_roles.h"

#include "core/model/error.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

namespace keypose {
namespace {

constexpr std::string_view kRoleNames[kRoleCount] = {
    "LShoulder", "RShoulder", "LElbow", "RElbow", "LWrist", "RWrist", "LFinger", "RFinger",
    "LKnee",     "RKnee",     "LAnkle", "RAnkle", "LToe",   "RToe",   "Neck",   "Head",
};

std::string lower(std::string_view s)
{
    std::string out(s);
    for (char& c : out)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

// Namespace prefixes ("mixamorig:", "Armature|") are not part of the joint's name.
std::string stripNamespace(std::string_view name)
{
    const auto cut = name.find_last_of(":|");
    return lower(cut == std::string_view::npos ? name : name.substr(cut + 1));
}

// One naming scheme: per body part (role without side), the joint names to try in order.
// Placeholders: {Left} -> Left/Right, {L} -> L/R, {l} -> l/r. Matching is case-insensitive.
struct Scheme {
    std::string_view name;
    std::vector<std::string_view> shoulder, elbow, wrist, finger, knee, ankle, toe, neck, head;
    std::string_view pelvis;  // empty: the root
    std::string_view fingerNote, toeNote;
};

// Whole schemes, not a pool of aliases: the same word means different joints in different
// schemes (cgspeed MB's "LeftShoulder" is the clavicle, 3dsMax's is the shoulder), so the first
// scheme in which every role resolves wins. Order and tables follow METHOD.md and the reference.
const std::vector<Scheme>& schemes()
{
    static const std::vector<Scheme> kSchemes = {
        {"cmu-cgspeed-mb", {"{Left}Arm"}, {"{Left}ForeArm"}, {"{Left}Hand"},
         {"{Left}HandIndex1", "{Left}FingerBase"}, {"{Left}Leg"}, {"{Left}Foot"},
         {"{Left}ToeBase", "{Left}Foot_End"}, {"Neck"}, {"Head"}, {}, {}, {}},
        {"cmu-cgspeed-daz", {"{l}Shldr"}, {"{l}ForeArm"}, {"{l}Hand"}, {"{l}Index1", "{l}Mid1"},
         {"{l}Shin"}, {"{l}Foot"}, {"{l}Foot_End"}, {"neck"}, {"head"}, {}, {},
         "toe: the foot's End Site (the Daz layout has no toe joint)"},
        {"cmu-asf", {"{l}humerus"}, {"{l}radius"}, {"{l}wrist"}, {"{l}fingers", "{l}hand"},
         {"{l}tibia"}, {"{l}foot"}, {"{l}toes", "{l}foot_End"}, {"lowerneck", "upperneck"},
         {"head"}, {}, {}, {}},
        {"bandai-namco", {"UpperArm_{L}"}, {"LowerArm_{L}"}, {"Hand_{L}"}, {"Hand_{L}_End"},
         {"LowerLeg_{L}"}, {"Foot_{L}"}, {"Toes_{L}"}, {"Neck"}, {"Head"}, "Hips",
         "finger: the hand's End Site (the Bandai Namco layout has no finger joint)", {}},
        {"joint-named", {"{Left}Shoulder"}, {"{Left}Elbow"}, {"{Left}Wrist"},
         {"{L}Fingers", "{Left}Fingers", "{l}hand", "{Left}Wrist_End"}, {"{Left}Knee"},
         {"{Left}Ankle"}, {"{Left}Toe", "{Left}Ankle_End"}, {"lowerneck", "Neck"}, {"Head"}, {},
         {}, {}},
        // Unity humanoid (also Mixamo-like exports with UpperArm/LowerArm).
        {"unity-humanoid", {"{Left}UpperArm"}, {"{Left}LowerArm", "{Left}Forearm"}, {"{Left}Hand"},
         {"{Left}IndexProximal", "{Left}Index1", "{Left}Hand_End"}, {"{Left}LowerLeg", "{Left}Shin", "{Left}Calf"},
         {"{Left}Foot"}, {"{Left}Toes", "{Left}ToeBase", "{Left}Foot_End"}, {"Neck"}, {"Head"}, "Hips",
         {}, {}},
        // Unreal mannequin.
        {"unreal", {"upperarm_{l}"}, {"lowerarm_{l}"}, {"hand_{l}"}, {"index_01_{l}", "hand_{l}_End"},
         {"calf_{l}"}, {"foot_{l}"}, {"ball_{l}", "foot_{l}_End"}, {"neck_01", "neck"}, {"head"},
         "pelvis", {}, {}},
        // Blender / Rigify-style suffixes.
        {"blender", {"upper_arm.{L}", "upperarm.{L}"}, {"forearm.{L}"}, {"hand.{L}"},
         {"f_index.01.{L}", "hand.{L}_End"}, {"shin.{L}"}, {"foot.{L}"}, {"toe.{L}", "foot.{L}_End"},
         {"neck"}, {"head"}, {}, {}, {}},
        // l_/L_ prefixed names with UpperArm/Forearm, Shin/Calf words.
        {"prefixed", {"{L}_UpperArm", "{L}_Shoulder", "{L}_Arm"}, {"{L}_Forearm", "{L}_LowerArm", "{L}_Elbow"},
         {"{L}_Hand", "{L}_Wrist"}, {"{L}_Index1", "{L}_Finger", "{L}_Fingers", "{L}_Hand_End"},
         {"{L}_Shin", "{L}_Calf", "{L}_LowerLeg", "{L}_Knee"}, {"{L}_Foot", "{L}_Ankle"},
         {"{L}_Toe", "{L}_Toes", "{L}_ToeBase", "{L}_Foot_End"}, {"Neck"}, {"Head"}, {}, {}, {}},
    };
    return kSchemes;
}

std::string expand(std::string_view pattern, char side)
{
    std::string out(pattern);
    auto replace = [&out](std::string_view from, std::string_view to) {
        for (auto pos = out.find(from); pos != std::string::npos; pos = out.find(from, pos + to.size()))
            out.replace(pos, from.size(), to);
    };
    replace("{Left}", side == 'L' ? "Left" : "Right");
    replace("{L}", side == 'L' ? "L" : "R");
    replace("{l}", side == 'L' ? "l" : "r");
    return lower(out);
}

const std::vector<std::string_view>& partPatterns(const Scheme& s, Role role)
{
    switch (role) {
    case Role::LShoulder: case Role::RShoulder: return s.shoulder;
    case Role::LElbow: case Role::RElbow: return s.elbow;
    case Role::LWrist: case Role::RWrist: return s.wrist;
    case Role::LFinger: case Role::RFinger: return s.finger;
    case Role::LKnee: case Role::RKnee: return s.knee;
    case Role::LAnkle: case Role::RAnkle: return s.ankle;
    case Role::LToe: case Role::RToe: return s.toe;
    case Role::Neck: return s.neck;
    case Role::Head: return s.head;
    }
    return s.head;
}

char sideOf(Role role)
{
    if (role == Role::Neck || role == Role::Head)
        return 0;
    return roleName(role)[0];
}

int findJoint(const std::vector<std::string>& names, const std::string& wanted)
{
    const auto it = std::find(names.begin(), names.end(), wanted);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

}  // namespace

std::string_view roleName(Role r)
{
    return kRoleNames[static_cast<int>(r)];
}

bool roleFromName(std::string_view name, Role& role, bool& isPelvis)
{
    const std::string wanted = lower(name);
    isPelvis = wanted == "pelvis";
    if (isPelvis)
        return true;
    for (int r = 0; r < kRoleCount; ++r) {
        if (lower(kRoleNames[r]) == wanted) {
            role = static_cast<Role>(r);
            return true;
        }
    }
    return false;
}

RoleMap findRoles(const Skeleton& skeleton, const std::map<std::string, std::string>& overrides)
{
    std::vector<std::string> names;
    names.reserve(skeleton.names.size());
    for (const auto& n : skeleton.names)
        names.push_back(stripNamespace(n));

    // Overrides name joints exactly (case-sensitive first, then case-insensitive).
    std::map<int, int> roleOverride;  // role index (kRoleCount = pelvis) -> joint
    for (const auto& [roleText, jointName] : overrides) {
        Role role{};
        bool pelvis = false;
        if (!roleFromName(roleText, role, pelvis))
            throw AnalysisError("unknown role '" + roleText +
                                "' in the joint mapping (roles: LShoulder … Head, Pelvis)");
        int j = skeleton.find(jointName);
        if (j < 0)
            j = findJoint(names, stripNamespace(jointName));
        if (j < 0)
            throw AnalysisError("joint mapping: no joint named '" + jointName + "' for role " +
                                roleText);
        roleOverride[pelvis ? kRoleCount : static_cast<int>(role)] = j;
    }

    std::string closestScheme;
    std::vector<std::string> closestMissing;
    for (const Scheme& scheme : schemes()) {
        RoleMap map;
        map.scheme = scheme.name;
        std::vector<std::string> missing;
        for (int r = 0; r < kRoleCount; ++r) {
            const Role role = static_cast<Role>(r);
            if (auto it = roleOverride.find(r); it != roleOverride.end()) {
                map.joints[r] = it->second;
                continue;
            }
            int found = -1;
            for (std::string_view pattern : partPatterns(scheme, role)) {
                found = findJoint(names, expand(pattern, sideOf(role)));
                if (found >= 0)
                    break;
            }
            if (found < 0)
                missing.emplace_back(roleName(role));
            map.joints[r] = found;
        }
        if (missing.empty()) {
            map.pelvis = 0;
            if (!scheme.pelvis.empty()) {
                if (int p = findJoint(names, lower(scheme.pelvis)); p >= 0)
                    map.pelvis = p;
            }
            if (auto it = roleOverride.find(kRoleCount); it != roleOverride.end())
                map.pelvis = it->second;
            if (!scheme.fingerNote.empty() && !roleOverride.count(static_cast<int>(Role::LFinger)))
                map.notes.emplace_back(scheme.fingerNote);
            if (!scheme.toeNote.empty() && !roleOverride.count(static_cast<int>(Role::LToe)))
                map.notes.emplace_back(scheme.toeNote);
            if (!roleOverride.empty())
                map.notes.emplace_back(std::to_string(roleOverride.size()) +
                                       " role(s) set by the joint mapping");
            return map;
        }
        if (closestScheme.empty() || missing.size() < closestMissing.size()) {
            closestScheme = scheme.name;
            closestMissing = missing;
        }
    }
    std::string list;
    for (const auto& m : closestMissing)
        list += (list.empty() ? "" : ", ") + m;
    throw AnalysisError("cannot find the joints for roles " + list + " (closest naming scheme: " +
                        closestScheme + "); give them with a joint mapping, e.g. --param map." +
                        closestMissing.front() + "=JOINT");
}

std::map<std::string, std::string> loadRoleMapping(const std::string& path)
{
    std::ifstream in(path);
    if (!in)
        throw ParseError(path, 0, 0, "cannot open the joint mapping file");
    std::map<std::string, std::string> out;
    std::string line;
    int lineNo = 0;
    auto trim = [](std::string s) {
        const auto b = s.find_first_not_of(" \t\r");
        const auto e = s.find_last_not_of(" \t\r");
        return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
    };
    while (std::getline(in, line)) {
        ++lineNo;
        if (const auto hash = line.find('#'); hash != std::string::npos)
            line.erase(hash);
        line = trim(line);
        if (line.empty())
            continue;
        const auto eq = line.find('=');
        if (eq == std::string::npos)
            throw ParseError(path, lineNo, 1, "expected 'ROLE = JOINT', found '" + line + "'");
        const std::string role = trim(line.substr(0, eq));
        const std::string joint = trim(line.substr(eq + 1));
        Role r{};
        bool pelvis = false;
        if (!roleFromName(role, r, pelvis))
            throw ParseError(path, lineNo, 1,
                             "expected a role name (LShoulder … Head, Pelvis), found '" + role + "'");
        if (joint.empty())
            throw ParseError(path, lineNo, static_cast<int>(eq) + 2, "expected a joint name after '='");
        out[role] = joint;
    }
    return out;
}

}  // namespace keypose
