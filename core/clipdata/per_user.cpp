#include "core/clipdata/per_user.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

namespace fs = std::filesystem;

namespace keypose {

PerUserBase perUserBase()
{
    PerUserBase out;
    fs::path base;
    std::error_code ec;
    if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg && fs::path(xdg).is_absolute())
        base = xdg;
    else if (const char* home = std::getenv("HOME"); home && *home)
        base = fs::path(home) / ".local" / "share";
    else if (const char* run = std::getenv("XDG_RUNTIME_DIR");
             run && *run && fs::path(run).is_absolute())
        base = run; // per-user, mode 0700, made by the login manager
    else {
        base = fs::temp_directory_path(ec) / ("keypose-" + std::to_string(::getuid()));
        out.privateBase = base.string();
    }
    out.folder = (base / "keypose").string();
    return out;
}

std::string perUserAnnotationFolder()
{
    return (fs::path(perUserBase().folder) / "annotations").string();
}

std::string xxh3Hex(const std::string& text)
{
    const XXH64_hash_t h = XXH3_64bits(text.data(), text.size());
    char name[17];
    std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(h));
    return name;
}

void makePerUserFolder(const std::string& folder, const std::string& privateBase)
{
    if (!privateBase.empty()) {
        // Anyone can create a name in /tmp first: made 0700, then accepted only if it is ours.
        if (::mkdir(privateBase.c_str(), 0700) != 0 && errno != EEXIST)
            throw std::runtime_error("cannot create " + privateBase + ": " + std::strerror(errno));
        struct stat st { };
        if (::lstat(privateBase.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)
            || st.st_uid != ::getuid() || (st.st_mode & 07777) != 0700)
            throw std::runtime_error("refusing the per-user folder " + privateBase
                + ": it is not a folder of yours with mode 0700 (remove it, or set HOME)");
    }
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec || !fs::is_directory(folder))
        throw std::runtime_error(
            "cannot create " + folder + (ec ? ": " + ec.message() : std::string()));
}

} // namespace keypose
