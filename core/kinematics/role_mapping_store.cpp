#include "core/kinematics/role_mapping_store.h"

#include "core/formats/safe_open.h"
#include "core/model/error.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace keypose {
namespace {

using Json = nlohmann::json;

Json readStore(const std::filesystem::path& file)
{
    // Absent: no mappings. A FIFO or device in its place: ParseError, never a hang.
    std::int64_t size = 0;
    const FilePtr f = openRegularFileIfExists(file.string(), &size);
    if (!f)
        return Json::object();
    const std::string text = readAll(f.get(), file.string(), size);
    try {
        Json j = Json::parse(text);
        if (!j.is_object() || (j.contains("mappings") && !j["mappings"].is_object()))
            throw ParseError(file.string(), 0, 0, "expected {\"mappings\": {signature: {role: joint}}}");
        return j;
    } catch (const Json::parse_error& e) {
        throw ParseError(file.string(), 0, 0, std::string("not a role-mapping file: ") + e.what());
    }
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
    std::map<std::string, std::string> out;
    for (const auto& [role, joint] : store["mappings"][signature].items())
        if (joint.is_string())
            out[role] = joint.get<std::string>();
    return out;
}

void RoleMappingStore::remember(const std::string& signature,
                                const std::map<std::string, std::string>& mapping)
{
    std::lock_guard lock(m_mutex);
    Json store = readStore(m_file);
    store["version"] = 1;
    if (!store.contains("mappings"))
        store["mappings"] = Json::object();
    if (mapping.empty())
        store["mappings"].erase(signature);
    else
        store["mappings"][signature] = mapping;
    std::filesystem::create_directories(m_file.parent_path());
    // Temp file (mkstemp: never a planted link) + rename: readers see the old or the new file.
    writeFileAtomically(m_file.string(), store.dump(2) + "\n", "the role mappings");
}

}  // namespace keypose
