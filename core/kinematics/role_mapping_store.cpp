#include "core/kinematics/role_mapping_store.h"

#include "core/model/error.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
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
    std::ifstream in(file, std::ios::binary);
    if (!in)
        return Json::object();
    std::stringstream text;
    text << in.rdbuf();
    return parseStore(text.str(), file.string());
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
    const std::filesystem::path tmp = m_file.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << store.dump(2) << '\n';
        if (!out)
            throw std::runtime_error("cannot write " + tmp.string());
    }
    std::filesystem::rename(tmp, m_file);  // atomic on POSIX: readers see old or new
}

}  // namespace keypose
