// Names one clip: its file, plus its library id when it belongs to a library, so that nothing
// turns ids into paths and back (issue 15). A plain value; an empty path is the demo clip.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace keypose {

struct ClipRef {
    ClipRef() = default;
    explicit ClipRef(
        std::string path, std::optional<std::int64_t> libraryId = {}, std::string asfPath = {})
        : path(std::move(path))
        , libraryId(libraryId)
        , asfPath(std::move(asfPath))
    {
    }

    std::string path; // the clip's file (absolute for a library clip); empty: the demo clip
    std::optional<std::int64_t> libraryId; // the library's clip id, when there is one
    std::string asfPath; // an .amc's skeleton when given explicitly (else found beside it)

    bool isDemo() const { return path.empty(); }
    // The clip's file name ("walk.bvh"), or "demo".
    std::string name() const;
};

} // namespace keypose
