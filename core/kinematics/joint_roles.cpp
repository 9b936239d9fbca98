#include "core/kinematics/joint_roles.h"

#include "core/kinematics/forward_kinematics.h"
#include "core/model/error.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <fstream>
#include <functional>
#include <sstream>
#include <unordered_map>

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

// One naming scheme: per body part (role without side), the joint names to try in order.
// Placeholders: {Left} -> Left/Right, {L} -> L/R, {l} -> l/r. Matching is case-insensitive.
struct Scheme {
    std::string_view name;
    std::vector<std::string_view> shoulder, elbow, wrist, finger, knee, ankle, toe, neck, head;
    std::string_view pelvis;  // empty: the root (used only when the structure says nothing)
};

// Whole schemes, not a pool of aliases: the same word means different joints in different
// schemes (cgspeed MB's "LeftShoulder" is the clavicle, 3dsMax's is the shoulder). They break
// ties inside the limbs the structure found (findRoles); a flat hierarchy falls back to the
// first scheme that names every role. Order and tables follow METHOD.md and the reference.
const std::vector<Scheme>& schemes()
{
    static const std::vector<Scheme> kSchemes = {
        {"cmu-cgspeed-mb", {"{Left}Arm"}, {"{Left}ForeArm"}, {"{Left}Hand"},
         {"{Left}HandIndex1", "{Left}FingerBase"}, {"{Left}Leg"}, {"{Left}Foot"},
         {"{Left}ToeBase", "{Left}Foot_End"}, {"Neck"}, {"Head"}, {}},
        {"cmu-cgspeed-daz", {"{l}Shldr"}, {"{l}ForeArm"}, {"{l}Hand"}, {"{l}Index1", "{l}Mid1"},
         {"{l}Shin"}, {"{l}Foot"}, {"{l}Foot_End"}, {"neck"}, {"head"}, {}},
        {"cmu-asf", {"{l}humerus"}, {"{l}radius"}, {"{l}wrist"}, {"{l}fingers", "{l}hand"},
         {"{l}tibia"}, {"{l}foot"}, {"{l}toes", "{l}foot_End"}, {"lowerneck", "upperneck"},
         {"head"}, {}},
        {"bandai-namco", {"UpperArm_{L}"}, {"LowerArm_{L}"}, {"Hand_{L}"}, {"Hand_{L}_End"},
         {"LowerLeg_{L}"}, {"Foot_{L}"}, {"Toes_{L}"}, {"Neck"}, {"Head"}, "Hips"},
        {"joint-named", {"{Left}Shoulder"}, {"{Left}Elbow"}, {"{Left}Wrist"},
         {"{L}Fingers", "{Left}Fingers", "{l}hand", "{Left}Wrist_End"}, {"{Left}Knee"},
         {"{Left}Ankle"}, {"{Left}Toe", "{Left}Ankle_End"}, {"lowerneck", "Neck"}, {"Head"}, {}},
        // Unity humanoid (also Mixamo-like exports with UpperArm/LowerArm).
        {"unity-humanoid", {"{Left}UpperArm"}, {"{Left}LowerArm", "{Left}Forearm"}, {"{Left}Hand"},
         {"{Left}IndexProximal", "{Left}Index1", "{Left}Hand_End"}, {"{Left}LowerLeg", "{Left}Shin", "{Left}Calf"},
         {"{Left}Foot"}, {"{Left}Toes", "{Left}ToeBase", "{Left}Foot_End"}, {"Neck"}, {"Head"}, "Hips"},
        // Unreal mannequin.
        {"unreal", {"upperarm_{l}"}, {"lowerarm_{l}"}, {"hand_{l}"}, {"index_01_{l}", "hand_{l}_End"},
         {"calf_{l}"}, {"foot_{l}"}, {"ball_{l}", "foot_{l}_End"}, {"neck_01", "neck"}, {"head"},
         "pelvis"},
        // Blender / Rigify-style suffixes.
        {"blender", {"upper_arm.{L}", "upperarm.{L}"}, {"forearm.{L}"}, {"hand.{L}"},
         {"f_index.01.{L}", "hand.{L}_End"}, {"shin.{L}"}, {"foot.{L}"}, {"toe.{L}", "foot.{L}_End"},
         {"neck"}, {"head"}, {}},
        // SMPL / SMPL-X body joints: L_Hand is the end of the hand (the finger role), L_Foot
        // the ball of the foot (the toe). Before "prefixed", whose L_Hand is a wrist.
        {"smpl", {"{L}_Shoulder"}, {"{L}_Elbow"}, {"{L}_Wrist"}, {"{L}_Hand", "{L}_Wrist_End"},
         {"{L}_Knee"}, {"{L}_Ankle"}, {"{L}_Foot", "{L}_Ankle_End"}, {"Neck"}, {"Head"}, "Pelvis"},
        // l_/L_ prefixed names with UpperArm/Forearm, Shin/Calf words.
        {"prefixed", {"{L}_UpperArm", "{L}_Shoulder", "{L}_Arm"}, {"{L}_Forearm", "{L}_LowerArm", "{L}_Elbow"},
         {"{L}_Hand", "{L}_Wrist"}, {"{L}_Index1", "{L}_Finger", "{L}_Fingers", "{L}_Hand_End"},
         {"{L}_Shin", "{L}_Calf", "{L}_LowerLeg", "{L}_Knee"}, {"{L}_Foot", "{L}_Ankle"},
         {"{L}_Toe", "{L}_Toes", "{L}_ToeBase", "{L}_Foot_End"}, {"Neck"}, {"Head"}, {}},
        // Kinect v2 SDK joint types: the side after the part; HandLeft is the palm's end (the
        // finger role, when it is not on top of the wrist), FootLeft the front of the foot.
        {"kinect-v2", {"Shoulder{Left}"}, {"Elbow{Left}"}, {"Wrist{Left}"},
         {"Hand{Left}", "HandTip{Left}", "Wrist{Left}_End"}, {"Knee{Left}"}, {"Ankle{Left}"},
         {"Foot{Left}", "Ankle{Left}_End"}, {"Neck"}, {"Head"}, "SpineBase"},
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

std::string_view roleSourceName(RoleSource s)
{
    switch (s) {
    case RoleSource::Name: return "name";
    case RoleSource::Structure: return "structure";
    case RoleSource::StandIn: return "stand-in";
    case RoleSource::User: return "mapping";
    }
    return "structure";
}

namespace {

constexpr double kBranch = 0.25;  // a branch shorter than this share of its longest sibling is not a limb
constexpr int R(Role r) { return static_cast<int>(r); }

// The body as the hierarchy shows it, before left and right are known.
struct Body {
    bool found = false;
    std::string why;           // when not found: why the skeleton is not a human body
    int pelvis = 0, chest = -1;
    std::array<int, 2> legs{-1, -1}, arms{-1, -1};  // first joint of each limb below pelvis/chest
    int headBranch = -1;       // first joint of the chest's branch to the head, -1 if none
};

struct Similarity {
    int a = -1, b = -1;
    double score = 1e300;  // lower is more alike
};

// The two branches of `candidates` most alike in length and joint count; names that claim
// opposite sides make a pair likelier, the same side unlikelier.
Similarity mostAlikePair(const SkeletonTree& tree, const std::vector<int>& candidates,
                         const std::vector<int>& size, const std::vector<int>& sideScore)
{
    Similarity best;
    for (size_t i = 0; i < candidates.size(); ++i)
        for (size_t k = i + 1; k < candidates.size(); ++k) {
            const int a = candidates[i], b = candidates[k];
            const double la = tree.branchLength(a), lb = tree.branchLength(b);
            double s = 1.0 - std::min(la, lb) / std::max(la, lb);
            s += std::abs(size[a] - size[b]) / double(std::max(size[a], size[b]));
            const int sa = sideScore[a], sb = sideScore[b];
            if ((sa > 0 && sb < 0) || (sa < 0 && sb > 0))
                s -= 0.5;
            else if ((sa > 0 && sb > 0) || (sa < 0 && sb < 0))
                s += 0.5;
            if (s < best.score)
                best = {a, b, s};
        }
    return best;
}

bool alike(const SkeletonTree& tree, int a, int b)
{
    const double la = tree.branchLength(a), lb = tree.branchLength(b);
    return std::min(la, lb) >= 0.5 * std::max(la, lb);
}

Body findBody(const SkeletonTree& tree, const std::vector<int>& size, const std::vector<int>& sideScore)
{
    Body body;
    // Pelvis: the first joint below the root where the tree splits into three or more limbs.
    int j = 0;
    std::vector<int> sig = tree.significantChildren(j, kBranch);
    while (sig.size() == 1) {
        j = sig.front();
        sig = tree.significantChildren(j, kBranch);
    }
    if (sig.size() < 3) {
        body.why = "no joint splits into two legs and a spine";
        return body;
    }
    body.pelvis = j;
    // Legs: the two most alike branches; the spine: a remaining branch that reaches a chest.
    const Similarity legs = mostAlikePair(tree, sig, size, sideScore);
    if (!alike(tree, legs.a, legs.b)) {
        body.why = "no two branches of the hips are alike (no pair of legs)";
        return body;
    }
    body.legs = {legs.a, legs.b};
    std::vector<int> rest;
    for (int c : sig)
        if (c != legs.a && c != legs.b)
            rest.push_back(c);
    std::sort(rest.begin(), rest.end(),
              [&](int a, int b) { return tree.branchLength(a) > tree.branchLength(b); });
    for (int spine : rest) {
        int k = spine;
        for (;;) {
            std::vector<int> s = tree.significantChildren(k, kBranch);
            if (s.size() == 1) {
                k = s.front();
                continue;
            }
            if (s.size() < 2)
                break;
            const Similarity arms = mostAlikePair(tree, s, size, sideScore);
            if (!alike(tree, arms.a, arms.b))
                break;
            body.chest = k;
            body.arms = {arms.a, arms.b};
            // The head: the longest other branch of the chest, however short.
            for (int c : tree.children[k])
                if (c != arms.a && c != arms.b && tree.branchLength(c) > 0 &&
                    (body.headBranch < 0 || tree.branchLength(c) > tree.branchLength(body.headBranch)))
                    body.headBranch = c;
            body.found = true;
            return body;
        }
    }
    body.why = "the spine does not split into two arms";
    return body;
}

// Roles of one limb from its chain (top, then the longest child down to a leaf).
struct LimbRoles {
    int upper = -1, middle = -1, end = -1, tip = -1;  // shoulder/elbow/wrist/finger or -/knee/ankle/toe
    RoleSource endSource = RoleSource::Structure, tipSource = RoleSource::Structure;
};

int nextBone(const SkeletonTree& tree, const std::vector<int>& chain, size_t after, double eps)
{
    for (size_t i = after + 1; i < chain.size(); ++i)
        if (tree.boneLength[chain[i]] > eps)
            return static_cast<int>(i);
    return -1;
}

// The tip beyond `endIdx` (finger, toe): the next joint that has a bone, else the next joint
// (an End Site on top of its parent), else the end joint itself.
void tipAfter(const SkeletonTree& tree, const Skeleton& s, const std::vector<int>& chain,
              size_t endIdx, double eps, LimbRoles& out)
{
    int t = nextBone(tree, chain, endIdx, eps);
    if (t < 0 && endIdx + 1 < chain.size())
        t = static_cast<int>(endIdx) + 1;
    out.tip = t < 0 ? chain[endIdx] : chain[t];
    out.tipSource = (t < 0 || s.endSite[out.tip]) ? RoleSource::StandIn : RoleSource::Structure;
}

// Arm: the upper arm is the longest bone below the chest's child; the shoulder is its top, the
// elbow its end, the wrist the end of the next bone, the finger the next bone's end after that.
bool armRoles(const SkeletonTree& tree, const Skeleton& s, int top, double eps, LimbRoles& out)
{
    const std::vector<int> chain = tree.chainFrom(top);
    if (chain.size() < 2)
        return false;
    size_t e = 1;
    for (size_t i = 2; i < chain.size(); ++i)
        if (tree.boneLength[chain[i]] > tree.boneLength[chain[e]])
            e = i;
    out.upper = chain[e - 1];
    out.middle = chain[e];
    int w = nextBone(tree, chain, e, eps);
    if (w < 0) {  // no forearm: the elbow's End Site or the elbow stands in for the wrist
        w = e + 1 < chain.size() ? static_cast<int>(e) + 1 : static_cast<int>(e);
        out.endSource = RoleSource::StandIn;
    }
    out.end = chain[w];
    if (s.endSite[out.end])
        out.endSource = RoleSource::StandIn;
    tipAfter(tree, s, chain, w, eps, out);
    return true;
}

// Leg: thigh and shin are the two longest bones below the pelvis's child; the knee joins them,
// the ankle ends the lower one, the toe ends the next bone.
bool legRoles(const SkeletonTree& tree, const Skeleton& s, int top, double eps, LimbRoles& out)
{
    const std::vector<int> chain = tree.chainFrom(top);
    if (chain.size() < 3)
        return false;
    size_t a = 1, b = 2;
    if (tree.boneLength[chain[b]] > tree.boneLength[chain[a]])
        std::swap(a, b);
    for (size_t i = 3; i < chain.size(); ++i) {
        const double l = tree.boneLength[chain[i]];
        if (l > tree.boneLength[chain[a]]) {
            b = a;
            a = i;
        } else if (l > tree.boneLength[chain[b]]) {
            b = i;
        }
    }
    const size_t knee = std::min(a, b), ankle = std::max(a, b);
    out.middle = chain[knee];
    out.end = chain[ankle];
    if (s.endSite[out.end])
        out.endSource = RoleSource::StandIn;
    tipAfter(tree, s, chain, ankle, eps, out);
    return true;
}

std::string joined(const Skeleton& s, int j) { return "'" + s.names[j] + "'"; }

void standInWarning(RoleMap& map, const Skeleton& s, Role role)
{
    static constexpr const char* kWords[kRoleCount] = {
        "Left shoulder", "Right shoulder", "Left elbow", "Right elbow", "Left wrist", "Right wrist",
        "Left finger",   "Right finger",   "Left knee",  "Right knee",  "Left ankle", "Right ankle",
        "Left toe",      "Right toe",      "Neck",       "Head"};
    const int j = map.joints[R(role)];
    const std::string name = kWords[R(role)];
    const bool finger = role == Role::LFinger || role == Role::RFinger;
    const bool toe = role == Role::LToe || role == Role::RToe;
    std::string text;
    if (finger || toe) {
        const char* part = finger ? "hand" : "foot";
        text = name + ": no " + (finger ? "finger" : "toe") + " joint, so " +
               (s.endSite[j] ? "the " + std::string(part) + "'s End Site " + joined(s, j)
                             : "the " + std::string(part) + " " + joined(s, j)) +
               " stands in";
    } else if (role == Role::Neck) {
        text = "Neck: no neck joint, so " + joined(s, j) + ", the joint below the head, stands in";
    } else if (role == Role::Head) {
        text = "Head: no head joint, so " + joined(s, j) + ", the top of the spine, stands in";
    } else {
        text = name + ": no such joint, so " + joined(s, j) + " stands in";
    }
    map.warnings.push_back({"role-stand-in", text, 0});
}

std::string lowerBase(std::string_view name) { return lower(baseName(name)); }

// The body part a joint's name states beyond doubt (-1: none): words that mean one role in
// every scheme. "Shoulder", "hand", "foot", "arm" and "leg" are left out: cgspeed's
// LeftShoulder is a clavicle, SMPL's L_Hand a finger, cgspeed's LeftFoot an ankle.
int partOfName(std::string_view jointName)
{
    static constexpr std::pair<std::string_view, Role> kWords[] = {
        {"elbow", Role::LElbow}, {"wrist", Role::LWrist}, {"knee", Role::LKnee},
        {"ankle", Role::LAnkle}, {"toe", Role::LToe},     {"neck", Role::Neck},
        {"head", Role::Head}};
    const std::string name = lowerBase(jointName);
    int part = -1;
    for (const auto& [word, role] : kWords)
        if (name.find(word) != std::string::npos) {
            if (part >= 0)
                return -1;  // two parts ("HeadNeck"): says nothing for sure
            part = R(role);
        }
    return part;
}

// A joint of the trunk by its name: spine, chest, pelvis (not a limb's).
bool isTrunkName(std::string_view jointName)
{
    const std::string name = lowerBase(jointName);
    for (std::string_view word : {"spine", "chest", "pelvis"})
        if (name.find(word) != std::string::npos)
            return true;
    return false;
}

// Same body part, either side: LElbow and RElbow are both "elbow".
int partOfRole(int r) { return r >= R(Role::Neck) ? r : r & ~1; }

// The rule names and shape must agree on (docs/method.md, "Names against the shape"): a role
// whose joint's name claims the other side or another body part, and a head below the hips of
// an upright rest pose, are warnings naming the joints — never returned silently. Stand-ins
// (a neighbour by definition) and the user's mapping are not checked.
void warnWhereNamesDisagree(const Skeleton& s, const Pose& rest, RoleMap& map)
{
    static constexpr const char* kSide[] = {"left", "right"};
    for (int r = 0; r < kRoleCount; ++r) {
        const int j = map.joints[r];
        if (j < 0 || map.source[r] == RoleSource::StandIn || map.source[r] == RoleSource::User)
            continue;
        // A limb role on the other side or on the trunk; the neck or head on a side.
        const Side side = sideOfName(s.names[j]);
        const Side want = r >= R(Role::Neck) ? Side::None : r % 2 == 0 ? Side::Left : Side::Right;
        if (side != Side::None && side != want)
            map.warnings.push_back({"role-name-conflict",
                                    std::string(roleName(static_cast<Role>(r))) + " is " +
                                        joined(s, j) + ", whose name says " +
                                        kSide[side == Side::Left ? 0 : 1],
                                    0});
        if (r < R(Role::Neck) && isTrunkName(s.names[j]))
            map.warnings.push_back({"role-name-conflict",
                                    std::string(roleName(static_cast<Role>(r))) + " is " +
                                        joined(s, j) + ", whose name says the trunk",
                                    0});
        const int part = partOfName(s.names[j]);
        if (part >= 0 && part != partOfRole(r)) {
            std::string word(roleName(static_cast<Role>(part)));
            if (part < R(Role::Neck))
                word = word.substr(1);  // "LElbow" -> "Elbow"
            for (char& c : word)
                c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            map.warnings.push_back({"role-name-conflict",
                                    std::string(roleName(static_cast<Role>(r))) + " is " +
                                        joined(s, j) + ", whose name says " + word,
                                    0});
        }
    }
    const int head = map.joints[R(Role::Head)];
    if (map.up.detected && head >= 0 && map.source[R(Role::Head)] != RoleSource::User) {
        const Eigen::Vector3d up = map.up.vector();
        if ((rest.positions[head] - rest.positions[map.pelvis]).dot(up) < 0)
            map.warnings.push_back({"role-head-below-hips",
                                    "Head " + joined(s, head) + " is below the hips " +
                                        joined(s, map.pelvis) + " in the rest pose (" +
                                        map.up.text() + " up)",
                                    0});
    }
}

}  // namespace

namespace {

// What every step of findRoles reads: the skeleton, its tree, its rest pose and its names.
struct RoleContext {
    const Skeleton& skeleton;
    SkeletonTree tree;
    std::vector<int> size, sideScore;  // joints below each joint; Left minus Right names below
    double extent = 0, eps = 0;
    Pose rest;
    std::unordered_map<std::string, int> byName;  // lower-cased base name -> first joint

    explicit RoleContext(const Skeleton& s) : skeleton(s), tree(s)
    {
        const int n = s.jointCount();
        size.assign(n, 1);
        sideScore.assign(n, 0);
        for (int j = n - 1; j >= 0; --j) {
            const Side side = sideOfName(s.names[j]);
            sideScore[j] += side == Side::Left ? 1 : side == Side::Right ? -1 : 0;
            if (const int p = s.parents[j]; p >= 0) {
                size[p] += size[j];
                sideScore[p] += sideScore[j];
            }
        }
        extent = n > 0 ? tree.reach[0] : 0.0;
        eps = 1e-6 * std::max(extent, 1e-12);
        if (n > 0)
            rest = restPose(s);
        byName.reserve(n);
        for (int j = n - 1; j >= 0; --j)
            byName[lowerBase(s.names[j])] = j;
    }
    const Eigen::Vector3d& at(int j) const { return rest.positions[j]; }
    bool samePlace(int a, int b) const { return (at(a) - at(b)).norm() <= eps; }
    // The scheme's joint for a role: its first pattern that names a joint `ok` accepts.
    int named(const Scheme& scheme, Role role, const std::function<bool(int)>& ok = {}) const
    {
        for (std::string_view pattern : partPatterns(scheme, role))
            if (auto it = byName.find(expand(pattern, sideOf(role))); it != byName.end())
                if (!ok || ok(it->second))
                    return it->second;
        return -1;
    }
    // Bones of some length from `a` down to its descendant `c`.
    int bonesBetween(int a, int c) const
    {
        int count = 0;
        for (; c >= 0 && c != a; c = skeleton.parents[c])
            count += tree.boneLength[c] > eps;
        return count;
    }
};

// The user's mapping as joints: role index (kRoleCount = pelvis) -> joint. Joint names match
// exactly, else case-insensitively without a namespace.
std::map<int, int> userMapping(const Skeleton& skeleton,
                               const std::map<std::string, std::string>& overrides)
{
    std::map<int, int> out;
    for (const auto& [roleText, jointName] : overrides) {
        Role role{};
        bool pelvis = false;
        if (!roleFromName(roleText, role, pelvis))
            throw AnalysisError("unknown role '" + roleText +
                                "' in the joint mapping (roles: LShoulder … Head, Pelvis)");
        int j = skeleton.find(jointName);
        for (int k = 0; k < skeleton.jointCount() && j < 0; ++k)
            if (lowerBase(skeleton.names[k]) == lowerBase(jointName))
                j = k;
        if (j < 0)
            throw AnalysisError("joint mapping: no joint named '" + jointName + "' for role " +
                                roleText);
        out[pelvis ? kRoleCount : static_cast<int>(role)] = j;
    }
    return out;
}

// A human trunk stands on its legs: the spine points away from both feet. Across both legs
// (within 60° of square): an animal's horizontal spine (the body is then not found). Anything
// else is a rest pose that is not a pose (Bandai Namco's bones all lie along ±X): geometry says
// nothing. Standing, the up axis is the coordinate axis within ~45° of feet → head top.
void readStance(const RoleContext& c, const std::array<LimbRoles, 2>& leg, Body& body, RoleMap& map)
{
    const Eigen::Vector3d spine = c.at(body.chest) - c.at(body.pelvis);
    auto cosToSpine = [&](int j) {
        const Eigen::Vector3d d = c.at(j) - c.at(body.pelvis);
        return spine.norm() > 0 && d.norm() > 0 ? spine.dot(d) / (spine.norm() * d.norm()) : 1.0;
    };
    const double c0 = cosToSpine(leg[0].end), c1 = cosToSpine(leg[1].end);
    auto across = [](double v) { return v >= -0.5 && v <= 0.5; };
    if (across(c0) && across(c1)) {
        body.found = false;
        body.why = "its spine does not rise above its legs in the rest pose";
    } else if (std::max(c0, c1) < -0.5) {
        const int headLeaf =
            body.headBranch >= 0 ? c.tree.chainFrom(body.headBranch).back() : body.chest;
        const Eigen::Vector3d u = c.at(headLeaf) - 0.5 * (c.at(leg[0].end) + c.at(leg[1].end));
        Eigen::Index k = 0;
        u.cwiseAbs().maxCoeff(&k);
        if (std::abs(u[k]) >= 0.7 * u.norm()) {
            map.up.axis = static_cast<int>(k);
            map.up.sign = u[k] > 0 ? 1 : -1;
            map.up.detected = true;
        }
    }
}

// Left and right: the names first, then the rest pose (left = up × forward, forward = where the
// toes point), else the first limb in the file (a `sides-guessed` warning). Swaps the pairs so
// that index 0 is the left limb.
void orderSides(const RoleContext& c, Body& body, std::array<LimbRoles, 2>& arm,
                std::array<LimbRoles, 2>& leg, RoleMap& map)
{
    bool guessed = false;
    auto leftFirst = [&](std::array<int, 2> tops, const std::array<LimbRoles, 2>& roles,
                         const Eigen::Vector3d& leftDir) {
        const int d = c.sideScore[tops[0]] - c.sideScore[tops[1]];
        if (d != 0)
            return d > 0;
        const double g = (c.at(roles[0].end) - c.at(roles[1].end)).dot(leftDir);
        if (std::abs(g) > 1e-3 * std::max(c.extent, 1e-12))
            return g > 0;
        guessed = true;
        return tops[0] < tops[1];
    };
    const Eigen::Vector3d up = map.up.vector();
    Eigen::Vector3d forward =
        (c.at(leg[0].tip) - c.at(leg[0].end)) + (c.at(leg[1].tip) - c.at(leg[1].end));
    forward -= forward.dot(up) * up;
    const Eigen::Vector3d leftDir = map.up.detected ? up.cross(forward) : Eigen::Vector3d::Zero();
    if (!leftFirst(body.legs, leg, leftDir))
        std::swap(leg[0], leg[1]), std::swap(body.legs[0], body.legs[1]);
    if (!leftFirst(body.arms, arm, leftDir))
        std::swap(arm[0], arm[1]), std::swap(body.arms[0], body.arms[1]);
    if (guessed)
        map.warnings.push_back({"sides-guessed",
                                "neither the joint names nor the rest pose tell left from right; "
                                "the first limb in the file is taken as the left one",
                                0});
}

// The structure's roles: the limbs' joints, then the head — down the head branch while it does
// not split (eyes) and has a joint below — and the neck, the branch's first joint.
void placeByStructure(const RoleContext& c, const Body& body, const std::array<LimbRoles, 2>& arm,
                      const std::array<LimbRoles, 2>& leg, RoleMap& map)
{
    for (int side = 0; side < 2; ++side) {  // L roles are even, R roles odd
        map.joints[R(Role::LShoulder) + side] = arm[side].upper;
        map.joints[R(Role::LElbow) + side] = arm[side].middle;
        map.joints[R(Role::LWrist) + side] = arm[side].end;
        map.source[R(Role::LWrist) + side] = arm[side].endSource;
        map.joints[R(Role::LFinger) + side] = arm[side].tip;
        map.source[R(Role::LFinger) + side] = arm[side].tipSource;
        map.joints[R(Role::LKnee) + side] = leg[side].middle;
        map.joints[R(Role::LAnkle) + side] = leg[side].end;
        map.source[R(Role::LAnkle) + side] = leg[side].endSource;
        map.joints[R(Role::LToe) + side] = leg[side].tip;
        map.source[R(Role::LToe) + side] = leg[side].tipSource;
    }
    if (body.headBranch < 0) {
        map.joints[R(Role::Head)] = map.joints[R(Role::Neck)] = body.chest;
        map.source[R(Role::Head)] = map.source[R(Role::Neck)] = RoleSource::StandIn;
        return;
    }
    int h = body.headBranch;
    for (;;) {
        int only = -1, count = 0;
        for (int k : c.tree.children[h])
            if (!c.skeleton.endSite[k])
                only = k, ++count;
        if (count != 1)
            break;
        h = only;
    }
    map.joints[R(Role::Head)] = h;
    map.joints[R(Role::Neck)] = h != body.headBranch ? body.headBranch : body.chest;
    if (h == body.headBranch)
        map.source[R(Role::Neck)] = RoleSource::StandIn;
}

// Names break the ties the structure leaves open: which of the joints at the same place (a
// zero-length bone) is the shoulder, elbow, wrist, knee, ankle or neck; which finger or toe
// below the hand or foot; which joint of the head branch is the head. The scheme whose names
// land in the most of the right limbs wins; a limb keeps its names only if they keep it a chain.
// Sets map.scheme ("<scheme>", "<scheme> + structure" or "by structure").
void breakTiesByNames(const RoleContext& c, const Body& body, RoleMap& map)
{
    const Skeleton& skeleton = c.skeleton;
    std::array<int, kRoleCount> region{};
    for (int side = 0; side < 2; ++side) {
        for (Role r : {Role::LShoulder, Role::LElbow, Role::LWrist, Role::LFinger})
            region[R(r) + side] = body.arms[side];
        for (Role r : {Role::LKnee, Role::LAnkle, Role::LToe})
            region[R(r) + side] = body.legs[side];
    }
    region[R(Role::Neck)] = region[R(Role::Head)] = body.headBranch;
    const std::array<int, kRoleCount> structural = map.joints;
    auto tieBreak = [&](Role role, int j, int top) {
        if (!isAncestorOrSelf(skeleton, top, j))
            return false;
        const int r = R(role);
        switch (role) {
        case Role::LFinger: case Role::RFinger:
        case Role::LToe: case Role::RToe:
            // Below the hand (foot) and not a joint on top of it (cgspeed's FingerBase is no
            // finger); an End Site there may still stand in (Bandai Namco's Hand_L_End).
            return j != structural[r - 2] && isAncestorOrSelf(skeleton, structural[r - 2], j) &&
                   (!c.samePlace(j, structural[r - 2]) || skeleton.endSite[j]);
        case Role::Head:
            return true;
        default:
            return c.samePlace(j, structural[r]);
        }
    };
    const Scheme* bestScheme = nullptr;
    std::array<int, kRoleCount> bestJoints{};
    int bestCount = 0;
    for (const Scheme& scheme : schemes()) {
        std::array<int, kRoleCount> js{};
        int count = 0;
        for (int r = 0; r < kRoleCount; ++r) {
            const Role role = static_cast<Role>(r);
            js[r] = region[r] >= 0
                        ? c.named(scheme, role, [&](int j) { return tieBreak(role, j, region[r]); })
                        : -1;
            count += js[r] >= 0;
        }
        if (count > bestCount) {
            bestCount = count;
            bestScheme = &scheme;
            bestJoints = js;
        }
    }
    int fromNames = 0;
    if (bestScheme) {
        std::array<int, kRoleCount> joints = map.joints;
        for (int r = 0; r < kRoleCount; ++r)
            if (bestJoints[r] >= 0)
                joints[r] = bestJoints[r];
        const std::vector<std::vector<Role>> limbs = {
            {Role::LShoulder, Role::LElbow, Role::LWrist, Role::LFinger},
            {Role::RShoulder, Role::RElbow, Role::RWrist, Role::RFinger},
            {Role::LKnee, Role::LAnkle, Role::LToe}, {Role::RKnee, Role::RAnkle, Role::RToe},
            {Role::Neck, Role::Head}};
        for (const auto& limb : limbs) {
            int prev = -1;
            bool ok = true;
            for (Role r : limb) {
                const int j = joints[R(r)];
                const bool tip = r == Role::LFinger || r == Role::RFinger || r == Role::LToe ||
                                 r == Role::RToe;
                if (prev >= 0 && (!isAncestorOrSelf(skeleton, prev, j) || (j == prev && !tip)))
                    ok = false;
                prev = j;
            }
            for (Role r : limb) {
                if (!ok || bestJoints[R(r)] < 0 || bestJoints[R(r)] == map.joints[R(r)]) {
                    fromNames += ok && bestJoints[R(r)] >= 0;
                    if (ok && bestJoints[R(r)] >= 0 && map.source[R(r)] == RoleSource::Structure)
                        map.source[R(r)] = RoleSource::Name;
                    continue;
                }
                map.joints[R(r)] = bestJoints[R(r)];
                map.source[R(r)] = skeleton.endSite[bestJoints[R(r)]] ? RoleSource::StandIn
                                                                       : RoleSource::Name;
                ++fromNames;
            }
        }
    }
    if (fromNames == kRoleCount)
        map.scheme = bestScheme->name;
    else if (fromNames > 0)
        map.scheme = std::string(bestScheme->name) + " + structure";
    else
        map.scheme = "by structure";
}

// Limb k (0/1 the left/right arm, 2/3 the left/right leg): its roles, top to tip.
std::vector<Role> limbRoles(int k)
{
    const int side = k % 2;
    if (k < 2)
        return {Role(R(Role::LShoulder) + side), Role(R(Role::LElbow) + side),
                Role(R(Role::LWrist) + side), Role(R(Role::LFinger) + side)};
    return {Role(R(Role::LKnee) + side), Role(R(Role::LAnkle) + side), Role(R(Role::LToe) + side)};
}

// The joints a scheme names for limb k, top to tip, when they make a chain inside the limb, one
// bone apart (joints on top of each other between them are fine), the tip below the end (-1 when
// not named); empty when they do not. One bone apart keeps a word that means two joints from
// moving a role: in cgspeed names renamed L_Shoulder, L_Arm, L_ForeArm, "L_Shoulder" (the
// clavicle) is two bones above "L_ForeArm".
std::vector<int> namedLimb(const RoleContext& c, const Body& body, const Scheme& scheme, int k)
{
    const Skeleton& skeleton = c.skeleton;
    const int top = k < 2 ? body.arms[k % 2] : body.legs[k % 2];
    const std::vector<Role> roles = limbRoles(k);
    std::vector<int> js;
    int prev = -1;
    for (size_t i = 0; i < roles.size(); ++i) {
        const bool tip = i + 1 == roles.size();
        const int j = c.named(scheme, roles[i], [&](int j) {
            if (!isAncestorOrSelf(skeleton, top, j) || (!tip && skeleton.endSite[j]))
                return false;
            if (prev < 0)
                return true;
            if (j == prev || !isAncestorOrSelf(skeleton, prev, j))
                return false;
            return tip ? !c.samePlace(j, prev) || skeleton.endSite[j]
                       : c.bonesBetween(prev, j) == 1;
        });
        if (j < 0 && !tip)
            return {};
        js.push_back(j);
        prev = j;
    }
    return js;
}

// Names that give a side and a body part win where the shape disagrees with them: a scheme that
// names a limb's joints as a chain inside that limb (namedLimb) overrides the longest-bone
// reading, which a forearm longer than the upper arm shifts one joint down the arm (Biovision's
// LeftCollar → LeftShoulder → LeftElbow → LeftWrist). The scheme used is the one naming the most
// limbs so, then agreeing most with the shape (`structural`), then the first. Each role moved
// from the shape's joint is a `role-name-override` warning naming both.
void overrideByNames(const RoleContext& c, const Body& body,
                     const std::array<int, kRoleCount>& structural, RoleMap& map)
{
    const Scheme* scheme = nullptr;
    std::array<std::vector<int>, 4> chosen;
    int bestLimbs = 0, bestAgree = -1;
    for (const Scheme& s : schemes()) {
        std::array<std::vector<int>, 4> limbs;
        int count = 0, agree = 0;
        for (int k = 0; k < 4; ++k) {
            limbs[k] = namedLimb(c, body, s, k);
            if (limbs[k].empty())
                continue;
            ++count;
            const std::vector<Role> roles = limbRoles(k);
            for (size_t i = 0; i < roles.size(); ++i)
                agree += limbs[k][i] == structural[R(roles[i])];
        }
        if (count > bestLimbs || (count == bestLimbs && count > 0 && agree > bestAgree)) {
            bestLimbs = count;
            bestAgree = agree;
            scheme = &s;
            chosen = limbs;
        }
    }
    if (!scheme)
        return;
    bool overridden = false;
    for (int k = 0; k < 4; ++k) {
        const std::vector<int>& js = chosen[k];
        const std::vector<Role> roles = limbRoles(k);
        if (js.empty())
            continue;
        bool moves = false;  // a named joint away from the one chosen (not one on top of it)
        for (size_t i = 0; i < roles.size(); ++i)
            moves = moves || (js[i] >= 0 && !c.samePlace(js[i], map.joints[R(roles[i])]));
        if (!moves)
            continue;
        overridden = true;
        for (size_t i = 0; i < roles.size(); ++i) {
            const int r = R(roles[i]);
            int j = js[i];
            RoleSource source = RoleSource::Name;
            if (j < 0) {  // the tip is not named: the shape's rule below the named end
                const int end = js[i - 1];
                const std::vector<int> chain = c.tree.chainFrom(end);
                const int t = nextBone(c.tree, chain, 0, c.eps);
                j = t >= 0 ? chain[t] : chain.size() > 1 ? chain[1] : end;
                source = t < 0 ? RoleSource::StandIn : RoleSource::Structure;
            }
            if (c.skeleton.endSite[j])
                source = RoleSource::StandIn;
            if (!c.samePlace(j, structural[r]))
                map.warnings.push_back(
                    {"role-name-override",
                     std::string(roleName(roles[i])) + ": the skeleton's shape puts it at " +
                         joined(c.skeleton, structural[r]) + ", the names at " +
                         joined(c.skeleton, j) + "; the names are used (" +
                         std::string(scheme->name) + ")",
                     0});
            map.joints[r] = j;
            map.source[r] = source;
        }
    }
    if (overridden) {
        int agreeing = 0;
        for (int r = 0; r < kRoleCount; ++r) {
            const int j = c.named(*scheme, static_cast<Role>(r));
            agreeing += j >= 0 && c.samePlace(j, map.joints[r]);
        }
        map.scheme = std::string(scheme->name) + (agreeing == kRoleCount ? "" : " + structure");
    }
}

// Not a human body by its structure: a scheme that names every role still maps it (a hierarchy
// the structure does not read: a flat one, or Kinect's rooted at SpineMid). False if none does.
// A finger (toe) is not a joint hanging on top of the named wrist (ankle), unless an End Site.
bool mapByWholeScheme(const RoleContext& c, RoleMap& map)
{
    const Skeleton& skeleton = c.skeleton;
    for (const Scheme& scheme : schemes()) {
        bool all = true;
        for (int r = 0; r < kRoleCount && all; ++r) {
            const Role role = static_cast<Role>(r);
            const bool tip = role == Role::LFinger || role == Role::RFinger ||
                             role == Role::LToe || role == Role::RToe;
            map.joints[r] = c.named(scheme, role, [&](int j) {
                const int end = tip ? map.joints[r - 2] : -1;
                return !tip || skeleton.endSite[j] || !isAncestorOrSelf(skeleton, end, j) ||
                       (j != end && !c.samePlace(j, end));
            });
            all = map.joints[r] >= 0;
        }
        if (all) {
            map.scheme = scheme.name;
            map.source.fill(RoleSource::Name);
            map.pelvis = 0;
            if (!scheme.pelvis.empty())
                if (auto it = c.byName.find(lower(scheme.pelvis)); it != c.byName.end())
                    map.pelvis = it->second;
            return true;
        }
    }
    map.joints.fill(-1);
    return false;
}

}  // namespace

RoleMap findRoles(const Skeleton& skeleton, const std::map<std::string, std::string>& overrides)
{
    const int n = skeleton.jointCount();
    RoleMap map;
    map.joints.fill(-1);
    map.source.fill(RoleSource::Structure);
    const std::map<int, int> roleOverride = userMapping(skeleton, overrides);
    const RoleContext c(skeleton);

    // 1. The body as the hierarchy shows it, its limbs' joints, and whether it stands.
    Body body = n > 0 ? findBody(c.tree, c.size, c.sideScore) : Body{};
    if (n == 0)
        body.why = "it has no joints";
    std::array<LimbRoles, 2> arm, leg;
    if (body.found && !(armRoles(c.tree, skeleton, body.arms[0], c.eps, arm[0]) &&
                        armRoles(c.tree, skeleton, body.arms[1], c.eps, arm[1]) &&
                        legRoles(c.tree, skeleton, body.legs[0], c.eps, leg[0]) &&
                        legRoles(c.tree, skeleton, body.legs[1], c.eps, leg[1]))) {
        body.found = false;
        body.why = "its limbs are too short a chain of joints";
    }
    if (body.found)
        readStance(c, leg, body, map);

    if (body.found) {
        // 2. Sides, the structure's joints, then the names: ties first, then overrides.
        map.pelvis = body.pelvis;
        orderSides(c, body, arm, leg, map);
        placeByStructure(c, body, arm, leg, map);
        const std::array<int, kRoleCount> structural = map.joints;
        breakTiesByNames(c, body, map);
        overrideByNames(c, body, structural, map);
    } else {
        body.found = mapByWholeScheme(c, map);
    }

    // 3. The user's mapping wins over both.
    for (const auto& [r, j] : roleOverride) {
        if (r == kRoleCount) {
            map.pelvis = j;
            continue;
        }
        map.joints[r] = j;
        map.source[r] = RoleSource::User;
    }
    const bool userComplete =
        std::all_of(map.joints.begin(), map.joints.end(), [](int j) { return j >= 0; });
    if (!body.found && userComplete) {
        body.found = true;
        map.scheme = "user mapping";
        for (int r = 0; r < kRoleCount; ++r)
            if (!roleOverride.count(r))
                map.source[r] = RoleSource::Name;
    }

    if (body.found) {
        map.featureJoints.assign(map.joints.begin(), map.joints.end());
        warnWhereNamesDisagree(skeleton, c.rest, map);
        for (int r = 0; r < kRoleCount; ++r)
            if (map.source[r] == RoleSource::StandIn)
                standInWarning(map, skeleton, static_cast<Role>(r));
        if (map.scheme == "by structure")
            map.warnings.push_back({"roles-by-structure",
                                    "the joint names follow no known naming scheme; the joints "
                                    "were chosen from the skeleton's shape",
                                    0});
        if (!roleOverride.empty())
            map.warnings.push_back({"role-mapping",
                                    std::to_string(roleOverride.size()) +
                                        " role(s) set by the joint mapping",
                                    0});
        return map;
    }

    // 4. Generic mode: every joint relative to the root (docs/method.md).
    map.generic = true;
    map.scheme = "generic";
    map.joints.fill(-1);
    map.pelvis = 0;
    map.up = UpAxis{};
    for (int j = 1; j < n; ++j)
        map.featureJoints.push_back(j);
    map.warnings.push_back(
        {"generic-skeleton",
         "not a human skeleton (" + body.why +
             "): the paper's 16 joints were not found, so keyposes come from the speed of every "
             "joint relative to the root",
         0});
    if (!roleOverride.empty())
        map.warnings.push_back({"role-mapping-unused",
                                "the joint mapping sets " + std::to_string(roleOverride.size()) +
                                    " of the 16 roles; all 16 are needed to treat this skeleton "
                                    "as a human body",
                                0});
    return map;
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
