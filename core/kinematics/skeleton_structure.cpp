#include "core/kinematics/skeleton_structure.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

namespace keypose {
namespace {

bool isSeparator(char c)
{
    return c == '_' || c == '.' || c == '-' || c == ' ' || c == ':' || c == '|';
}

bool isUpper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool isLower(char c) { return std::islower(static_cast<unsigned char>(c)) != 0; }

Side sideLetter(char c)
{
    if (c == 'l' || c == 'L')
        return Side::Left;
    if (c == 'r' || c == 'R')
        return Side::Right;
    return Side::None;
}

}  // namespace

std::string_view baseName(std::string_view jointName)
{
    const auto cut = jointName.find_last_of(":|");
    return cut == std::string_view::npos ? jointName : jointName.substr(cut + 1);
}

Side sideOfName(std::string_view jointName)
{
    const std::string_view name = baseName(jointName);
    std::string l(name);
    for (char& c : l)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const auto left = l.find("left");
    const auto right = l.find("right");
    if (left != std::string::npos || right != std::string::npos)
        return left < right ? Side::Left : Side::Right;
    // An "l"/"r" token between separators: "L_Hip", "hand_l", "Bip01 L Thigh", "hand.L".
    for (size_t b = 0; b < l.size();) {
        size_t e = b;
        while (e < l.size() && !isSeparator(l[e]))
            ++e;
        if (e - b == 1 && sideLetter(l[b]) != Side::None)
            return sideLetter(l[b]);
        b = e + 1;
    }
    const size_t n = name.size();
    const bool anyLower = std::any_of(name.begin(), name.end(), isLower);
    // A side letter before a capitalised word: "LHipJoint", "lShldr" (not "LOWERBACK").
    if (n >= 3 && anyLower && isUpper(name[1]) && sideLetter(name[0]) != Side::None)
        return sideLetter(name[0]);
    // A capital side letter after a lower-case word: "ArmL", "HandR".
    if (n >= 3 && isUpper(name[n - 1]) && isLower(name[n - 2]) && sideLetter(name[n - 1]) != Side::None)
        return sideLetter(name[n - 1]);
    // CMU ASF bones: side letter + a body part ("lhumerus"), not "lowerback".
    static constexpr std::array<std::string_view, 14> kParts = {
        "hipjoint", "femur", "tibia", "foot", "toes", "clavicle", "humerus",
        "radius",   "wrist", "hand",  "fingers", "thumb", "shldr", "collar"};
    if (n >= 4 && sideLetter(l[0]) != Side::None &&
        std::find(kParts.begin(), kParts.end(), std::string_view(l).substr(1)) != kParts.end())
        return sideLetter(l[0]);
    return Side::None;
}

SkeletonTree::SkeletonTree(const Skeleton& skeleton)
{
    const int n = skeleton.jointCount();
    children.resize(n);
    boneLength.resize(n);
    reach.assign(n, 0.0);
    longestChild.assign(n, -1);
    for (int j = 0; j < n; ++j) {
        boneLength[j] = skeleton.parents[j] >= 0 ? skeleton.offsets[j].norm() : 0.0;
        if (skeleton.parents[j] >= 0)
            children[skeleton.parents[j]].push_back(j);
    }
    // Parents come before children: one backward pass settles every reach.
    for (int j = n - 1; j >= 0; --j) {
        for (int c : children[j]) {
            const double b = branchLength(c);
            if (longestChild[j] < 0 || b > branchLength(longestChild[j]) + 1e-12) {
                longestChild[j] = c;
                reach[j] = b;
            }
        }
    }
}

std::vector<int> SkeletonTree::chainFrom(int c) const
{
    std::vector<int> out;
    for (; c >= 0; c = longestChild[c])
        out.push_back(c);
    return out;
}

std::vector<int> SkeletonTree::significantChildren(int j, double fraction) const
{
    std::vector<int> out;
    if (longestChild[j] < 0)
        return out;
    const double longest = branchLength(longestChild[j]);
    for (int c : children[j])
        if (branchLength(c) > 0 && branchLength(c) >= fraction * longest)
            out.push_back(c);
    return out;
}

bool isAncestorOrSelf(const Skeleton& skeleton, int ancestor, int j)
{
    for (; j >= 0; j = skeleton.parents[j])
        if (j == ancestor)
            return true;
    return false;
}

Eigen::Vector3d UpAxis::vector() const
{
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v[axis] = sign;
    return v;
}

std::string UpAxis::text() const
{
    std::string s = sign > 0 ? "+" : "-";
    s += static_cast<char>('X' + axis);
    return s;
}

std::string lengthUnitName(double u)
{
    auto near = [u](double v) { return std::abs(u - v) <= 1e-6 * v; };
    if (near(1.0))
        return "metres";
    if (near(0.1))
        return "decimetres";
    if (near(0.01))
        return "centimetres";
    if (near(0.001))
        return "millimetres";
    if (near(0.0254))
        return "inches";
    if (near(0.0254 / 0.45))
        return "CMU units (inches / 0.45)";
    if (u > 0)
        return "units of " + std::to_string(u) + " m";
    return "";
}

double guessUnitFromBodyHeight(double h)
{
    // A person is 1.2–2.3 m tall (children and tall adults; rest-pose height without the hair).
    constexpr double kLow = 1.2, kHigh = 2.3;
    for (double unit : {1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45, 0.1})
        if (h * unit >= kLow && h * unit <= kHigh)
            return unit;
    return 0.0;
}

}  // namespace keypose
