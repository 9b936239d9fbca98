// A role mapping set once is remembered for its skeleton: a small JSON file of
// skeleton signature -> {role: joint}, in a directory the caller chooses (the GUI: the per-user
// data folder; the CLI: --mapping-store DIR; later the library, library-wide).
#pragma once

#include "core/model/skeleton.h"

#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace keypose {

// Same joint names and hierarchy -> same signature (16 hex digits, FNV-1a 64 of every joint's
// name and parent index). Offsets and channels are left out: re-exports of one rig keep it.
std::string skeletonSignature(const Skeleton& skeleton);

// The text of a role_mappings.json: signature -> {role: joint}, read as lookup() reads the file
// (joints that are not strings skipped). Malformed: ParseError naming `name`.
std::map<std::string, std::map<std::string, std::string>> roleMappingsFromJsonText(
    const std::string& text, const std::string& name);

class RoleMappingStore {
public:
    // Uses `directory`/role_mappings.json (the directory is created on the first remember()).
    explicit RoleMappingStore(std::filesystem::path directory);

    // The mapping remembered for this signature, if any. Throws ParseError on a corrupt file.
    std::optional<std::map<std::string, std::string>> lookup(const std::string& signature) const;
    // Remembers (replaces) the mapping for this signature; an empty mapping forgets it. Under an
    // flock on `role_mappings.json.lock` the file is read again and rewritten with only this
    // signature changed, atomically (temporary file, fsync, rename): two processes remembering
    // different rigs both keep theirs. Safe across threads and processes.
    void remember(const std::string& signature, const std::map<std::string, std::string>& mapping);

    const std::filesystem::path& file() const { return m_file; }

private:
    std::filesystem::path m_file;
    mutable std::mutex m_mutex;
};

}  // namespace keypose
