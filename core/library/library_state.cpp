#include "core/library/library_state.h"

#include "core/clipdata/clip_home.h"
#include "core/formats/reader_registry.h"

#include "core/formats/clip_loader.h"
#include "core/kinematics/role_mapping_store.h"
#include "core/library/library_error.h"
#include "core/library/scanner.h"

#include <filesystem>

namespace fs = std::filesystem;

namespace keypose::library {

std::string LibraryState::abs(const std::string& rel) const
{
    return (fs::path(location.root) / rel).string();
}

std::string LibraryState::clipPath(const std::string& rel) const
{
    if (!insideRoot(location.root, rel, false))
        throw LibraryError(abs(rel)
            + ": error: invalid clip: its stored path leads outside "
              "the library (not read)");
    return abs(rel);
}

Clip LibraryState::load(const std::string& rel, const Params& p) const
{
    return loadForLibrary(clipPath(rel), p, realRoot, followLinks);
}

Params LibraryState::paramsFor(const Store& s, std::int64_t id) const
{
    Params p;
    applyValues(p, s.libraryParams());
    applyValues(p, s.clipOverrides(id));
    return p;
}

std::optional<ClipRow> LibraryState::clipRow(std::int64_t id) const
{
    std::lock_guard lock(mutex);
    const auto c = store->clip(id);
    if (!c)
        return std::nullopt;
    const auto cache = withCache(*store, [&] { return store->cacheEntries(); });
    const KeyposeEdits edits = store->edits(id);
    auto e = cache.find(id);
    return row(*c, e == cache.end() ? nullptr : &e->second, &edits, store->tags(id),
        store->hasTruth(id));
}

ClipRow LibraryState::row(const StoredClip& c, const CacheEntry* e, const KeyposeEdits* edits,
std::vector<std::string> tags, bool hasTruth) const
{
    ClipRow r;
    r.id = c.id;
    r.relPath = c.relPath;
    r.format = c.format;
    r.size = c.size;
    r.mtimeNs = c.mtimeNs;
    r.missing = c.missing;
    r.note = c.note;
    r.rating = c.rating;
    r.label = parseLabel(c.label).value_or(ColourLabel::None);
    r.tags = std::move(tags);
    r.hasTruth = hasTruth;
    r.edited = edits && !edits->empty();
    if (e) {
        r.frames = e->frames;
        r.fps = e->fps;
        r.duration = e->fps > 0 ? e->frames / e->fps : 0;
        r.joints = e->joints;
        r.layout = e->layout;
        r.problem = e->problem;
        r.analysed = e->problem.empty();
        if (r.analysed) {
            r.automaticKeyposes = static_cast<int>(e->automatic.size());
            r.automatic = e->automatic;
            r.keyposes = edits ? applyEdits(e->automatic, *edits) : e->automatic;
        }
    }
    return r;
}

NameValues paramsToValues(const Params& p)
{
    NameValues v = p.list();
    // list() shows fps 0 as "clip", which set() does not read back.
    for (auto& [name, value] : v)
        if (name == "fps" && p.fps <= 0)
            value = "0";
    for (const auto& [role, joint] : p.roleMap)
        v.emplace_back("map." + role, joint);
    return v;
}

void applyValues(Params& p, const NameValues& values)
{
    for (const auto& [n, v] : values)
        p.set(n, v);
}

// The clip as the library reads it: at the library's or the clip's frame rate override. Unless
// the library follows links (index --follow-links), a clip or .asf that resolves to outside the
// library (a link planted after indexing) is refused before anything is read.
Clip loadForLibrary(
    const std::string& path, const Params& params, const std::string& realRoot, bool followLinks)
{
    LoadOptions load;
    if (params.fps > 0)
        load.fps = params.fps;
    auto checkInside = [&](const std::string& file) {
        if (!followLinks && !under(canonicalOr(file), realRoot))
            throw ParseError(file, 0, 0,
                "expected a file inside the library, found a link to outside it (not read; "
                "index --follow-links allows it)");
    };
    checkInside(path);
    const std::vector<std::string> companions = companionFiles(path);
    for (const std::string& file : companions)
        checkInside(file);
    load.companions = companions; // read exactly the files checked here
    return loadClip(path, load);
}

std::vector<int> addedFrames(const KeyposeEdits& edits)
{
    std::vector<int> out;
    for (auto [frame, on] : edits.overrides)
        if (on)
            out.push_back(frame);
    return out;
}

} // namespace keypose::library
