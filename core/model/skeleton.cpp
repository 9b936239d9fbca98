#include "core/model/skeleton.h"

namespace keypose {

std::string_view channelName(Channel c)
{
    static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                  "Xrotation", "Yrotation", "Zrotation"};
    return kNames[static_cast<int>(c)];
}

int Skeleton::channelCount() const
{
    int n = 0;
    for (const auto& c : channels)
        n += static_cast<int>(c.size());
    return n;
}

int Skeleton::find(std::string_view name) const
{
    for (int j = 0; j < jointCount(); ++j)
        if (names[j] == name)
            return j;
    return -1;
}

int Skeleton::addJoint(std::string name, int parent, const Eigen::Vector3d& offset,
                       std::vector<Channel> jointChannels, bool isEndSite)
{
    const int first = channelCount();
    names.push_back(std::move(name));
    parents.push_back(parent);
    offsets.push_back(offset);
    channels.push_back(std::move(jointChannels));
    firstChannel.push_back(first);
    endSite.push_back(isEndSite);
    axes.push_back(Eigen::Matrix3d::Identity());
    return jointCount() - 1;
}

}  // namespace keypose
