#include "core/kinematics/role_mapping_store.h"

#include "core/formats/safe_open.h"
#include "core/model/error.h"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sys/file.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <sstream>

namespace keypose {
namespace {

using Json = nlohmann::json;

Json parseStore(const std::string& text, const std::string& name)
{
    try {
        Json j = Json::parse(text);
        if (!j.is_object() || (j.contains("mappings") && !j["mappings"].is_object()))
            throw ParseError(name, 0, 0, "expected {\"mappings\": {signature: {role: joint}}}");
        return j;
    } catch (const Json::parse_error& e) {
        throw ParseError(name, 0, 0, std::string("not a role-mapping file: ") + e.what());
    } catch (const Json::exception&) {
        // parse() throws out_of_range 406 for a number beyond a double (1e999).
        throw ParseError(name, 0, 0, "not a role-mapping file: a number is out of range");
    }
}

Json readStore(const std::filesystem::path& file)
{
    // Absent: no mappings. A FIFO or device in its place: ParseError, never a hang.
    std::int64_t size = 0;
    const FilePtr f = openRegularFileIfExists(file.string(), &size);
    if (!f)
        return Json::object();
    return parseStore(readAll(f.get(), file.string(), size), file.string());
}

// The mapping stored under one signature, as lookup() returns it: joints that are not strings
// are skipped.
std::map<std::string, std::string> mappingOf(const Json& entry)
{
    std::map<std::string, std::string> out;
    for (const auto& [role, joint] : entry.items())
        if (joint.is_string())
            out[role] = joint.get<std::string>();
    return out;
}

}  // namespace

std::string skeletonSignature(const Skeleton& skeleton)
{
    std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64
    auto mix = [&h](unsigned char c) {
        h ^= c;
        h *= 1099511628211ull;
    };
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        for (char c : skeleton.names[j])
            mix(static_cast<unsigned char>(c));
        mix(0);
        for (char c : std::to_string(skeleton.parents[j]))
            mix(static_cast<unsigned char>(c));
        mix('\n');
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

RoleMappingStore::RoleMappingStore(std::filesystem::path directory)
    : m_file(std::move(directory) / "role_mappings.json")
{
}

std::optional<std::map<std::string, std::string>> RoleMappingStore::lookup(const std::string& signature) const
{
    std::lock_guard lock(m_mutex);
    const Json store = readStore(m_file);
    if (!store.contains("mappings") || !store["mappings"].contains(signature))
        return std::nullopt;
    return mappingOf(store["mappings"][signature]);
}

std::map<std::string, std::map<std::string, std::string>> roleMappingsFromJsonText(
    const std::string& text, const std::string& name)
{
    const Json store = parseStore(text, name);
    std::map<std::string, std::map<std::string, std::string>> out;
    if (store.contains("mappings"))
        for (const auto& [signature, entry] : store["mappings"].items())
            out[signature] = mappingOf(entry);
    return out;
}

namespace {

// An exclusive flock on `<file>.lock` for the scope (other processes wait; released by close).
class FileLock {
public:
    explicit FileLock(const std::filesystem::path& file)
        : m_fd(::open((file.string() + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW,
              0644))
    {
        if (m_fd < 0)
            throw std::runtime_error(file.string() + ".lock: cannot open: " + std::strerror(errno));
        while (::flock(m_fd, LOCK_EX) != 0)
            if (errno != EINTR)
                throw std::runtime_error(file.string() + ".lock: cannot lock: " + std::strerror(errno));
    }
    ~FileLock() { ::close(m_fd); }
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;

private:
    int m_fd;
};

}  // namespace

void RoleMappingStore::remember(const std::string& signature,
                                const std::map<std::string, std::string>& mapping)
{
    std::lock_guard lock(m_mutex);
    std::filesystem::create_directories(m_file.parent_path());
    // Another process may remember another rig at the same moment: under the file lock the file
    // is read again and rewritten with only this signature changed, so both keep theirs.
    const FileLock fileLock(m_file);
    Json store = readStore(m_file);
    store["version"] = 1;
    if (!store.contains("mappings"))
        store["mappings"] = Json::object();
    if (mapping.empty())
        store["mappings"].erase(signature);
    else
        store["mappings"][signature] = mapping;
    // Temp file (mkstemp: never a planted link) + rename: readers see the old or the new file.
    writeFileAtomically(m_file.string(), store.dump(2) + "\n", "the role mappings");
}

}  // namespace keypose
