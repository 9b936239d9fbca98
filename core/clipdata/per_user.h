// The one per-user data folder scheme (issue 15): $XDG_DATA_HOME/keypose, else
// ~/.local/share/keypose, else $XDG_RUNTIME_DIR/keypose, else /tmp/keypose-<uid>/keypose (made
// 0700 and refused unless it is this user's) — the rules library::locate uses for a read-only
// library's databases. A read-only folder's annotations live under <that>/annotations, keyed by
// XXH3-64 of the clip's absolute path.
#pragma once

#include <string>

namespace keypose {

struct PerUserBase {
    std::string folder; // ".../keypose"
    std::string privateBase; // "/tmp/keypose-<uid>" when that is the base (to be made 0700)
};
// Creates nothing.
PerUserBase perUserBase();
// perUserBase().folder + "/annotations".
std::string perUserAnnotationFolder();
// 16 hex digits of XXH3-64 of `text`.
std::string xxh3Hex(const std::string& text);
// Makes `folder` (and parents); the private /tmp base is made 0700 and checked to be this
// user's, not a link. Throws std::runtime_error saying why not.
void makePerUserFolder(const std::string& folder, const std::string& privateBase);

} // namespace keypose
