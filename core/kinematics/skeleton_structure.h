// What a skeleton's hierarchy and rest pose say about it, before any name is read: children,
// chain lengths, branches, the side a joint's name claims, the up axis and the length unit.
#pragma once

#include "core/model/skeleton.h"

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace keypose {

// The side a joint name claims, in any convention in use: Left/Right anywhere ("LeftArm",
// "ShoulderLeft", "left_hip"), an L/R token with a separator ("L_Hip", "hand_l", "Bip01 L Thigh",
// "hand.L"), a side letter before a capital ("lShldr", "LHipJoint"), a capital side letter after
// a lower-case word ("ArmL"), CMU ASF bones ("lhumerus"). Namespaces ("mixamorig:") are ignored.
enum class Side { None, Left, Right };
Side sideOfName(std::string_view jointName);

// The joint's own name: namespace prefixes ("mixamorig:", "Armature|") cut off.
std::string_view baseName(std::string_view jointName);

// The hierarchy as lengths: a joint's longest chain below it decides which branches are limbs.
struct SkeletonTree {
    std::vector<std::vector<int>> children;
    std::vector<double> boneLength;  // |offset| from the parent
    std::vector<double> reach;       // longest path length from the joint down to a leaf
    std::vector<int> longestChild;   // child on that path, -1 for a leaf

    explicit SkeletonTree(const Skeleton& skeleton);
    // Length of the branch that starts at child c: its bone plus its reach.
    double branchLength(int c) const { return boneLength[c] + reach[c]; }
    // c, then the longest child of c, … down to a leaf.
    std::vector<int> chainFrom(int c) const;
    // Children whose branch is at least `fraction` of the longest branch of `j`.
    std::vector<int> significantChildren(int j, double fraction) const;
};

// True when `ancestor` is `j` or one of its ancestors.
bool isAncestorOrSelf(const Skeleton& skeleton, int ancestor, int j);

// A coordinate axis with a sign: 0 = X, 1 = Y, 2 = Z.
struct UpAxis {
    int axis = 1;
    int sign = 1;
    bool detected = false;  // false: assumed (Y up) because the rest pose does not show it
    Eigen::Vector3d vector() const;
    std::string text() const;  // "+Y", "+Z (detected)"…
};

// Name of a length unit from its size in metres ("centimetres", "inches", …; "" if unknown).
std::string lengthUnitName(double unitToMetres);
// The unit a human body of `height` file units was captured in (1.2–2.3 m tall), 0 if none fits.
double guessUnitFromBodyHeight(double height);

}  // namespace keypose
