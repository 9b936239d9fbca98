// The pose descriptor moved to core/kinematics (the alignment of clips uses it too); these names
// keep the library's code as it was.
#pragma once

#include "core/kinematics/pose_descriptor.h"

namespace keypose::library {
using keypose::Descriptor;
using keypose::descriptorDistance;
using keypose::kDescriptorSize;
using keypose::mirrored;
using keypose::poseDescriptor;
} // namespace keypose::library
