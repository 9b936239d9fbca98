#include "core/model/clip.h"

#include <filesystem>

namespace keypose {

std::string Clip::name() const
{
    return std::filesystem::path(path).filename().string();
}

}  // namespace keypose
