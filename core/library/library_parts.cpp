#include "core/library/library_parts.h"

#include "core/library/library_error.h"
#include "core/library/library_state.h"

#include <cctype>
#include <filesystem>
#include <map>
#include <mutex>

namespace fs = std::filesystem;

namespace keypose::library {

namespace {
// Every id must name a clip; checked inside the write transaction, so nothing is stored when
// one does not.
void requireClips(const Store& store, const std::vector<std::int64_t>& ids)
{
    for (std::int64_t id : ids)
        if (!store.clip(id))
            throw LibraryError("no clip with id " + std::to_string(id) + " (nothing stored)");
}

// One write transaction over the clips given: every id checked first, then `change` per clip.
template <class Change>
void changeEachClip(LibraryState& state, const std::vector<std::int64_t>& ids, Change change)
{
    std::lock_guard lock(state.mutex);
    Store::Transaction tx(*state.store);
    requireClips(*state.store, ids);
    for (std::int64_t id : ids)
        change(*state.store, id);
    tx.commit();
}
} // namespace

void Curating::setRating(const std::vector<std::int64_t>& ids, int rating)
{
    if (rating < 0 || rating > kMaxRating)
        throw LibraryError("rating " + std::to_string(rating)
            + ": error: a rating is 0 to " + std::to_string(kMaxRating) + " stars");
    changeEachClip(m_state, ids, [&](Store& s, std::int64_t id) { s.setRating(id, rating); });
}

void Curating::setLabel(const std::vector<std::int64_t>& ids, ColourLabel label)
{
    const std::string name = labelName(label);
    changeEachClip(m_state, ids, [&](Store& s, std::int64_t id) { s.setLabel(id, name); });
}

void Curating::addTag(const std::vector<std::int64_t>& ids, const std::string& tag)
{
    const std::string t = normaliseTag(tag);
    changeEachClip(m_state, ids, [&](Store& s, std::int64_t id) { s.addTag(id, t); });
}

void Curating::removeTag(const std::vector<std::int64_t>& ids, const std::string& tag)
{
    const std::string t = normaliseTag(tag);
    changeEachClip(m_state, ids, [&](Store& s, std::int64_t id) { s.removeTag(id, t); });
}

Curation Curating::curation(std::int64_t id) const
{
    std::lock_guard lock(m_state.mutex);
    const auto c = m_state.store->clip(id);
    if (!c)
        throw LibraryError("no clip with id " + std::to_string(id));
    return { c->rating, parseLabel(c->label).value_or(ColourLabel::None), m_state.store->tags(id) };
}

std::vector<std::string> Curating::allTags() const
{
    std::map<std::int64_t, std::vector<std::string>> tags;
    {
        std::lock_guard lock(m_state.mutex);
        tags = m_state.store->allTags();
    }
    // Keyed by the ASCII-lower-cased tag (NOCASE): sorted and once per spelling class.
    std::map<std::string, std::string> byKey;
    for (const auto& [id, list] : tags)
        for (const std::string& t : list) {
            std::string key = t;
            for (char& c : key)
                c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            byKey.emplace(std::move(key), t);
        }
    std::vector<std::string> out;
    for (auto& [key, t] : byKey)
        out.push_back(t);
    return out;
}

namespace {
Params clipParams(const LibraryState& state, std::int64_t id)
{
    std::lock_guard lock(state.mutex);
    return state.paramsFor(*state.store, id);
}
} // namespace

bool LibrarySettings::followLinks() const
{
    std::lock_guard lock(m_state.mutex);
    return m_state.followLinks;
}

void LibrarySettings::setFollowLinks(bool follow)
{
    std::lock_guard lock(m_state.mutex);
    m_state.store->setMeta("follow_links", follow ? "1" : "0");
    m_state.followLinks = follow;
}

Params LibrarySettings::libraryParams() const
{
    std::lock_guard lock(m_state.mutex);
    Params p;
    applyValues(p, m_state.store->libraryParams());
    return p;
}

void LibrarySettings::setLibraryParams(const Params& p)
{
    p.validate();
    std::lock_guard lock(m_state.mutex);
    Store::Transaction tx(*m_state.store);
    m_state.store->setLibraryParams(paramsToValues(p));
    tx.commit();
}

void LibrarySettings::setLibraryParam(const std::string& name, const std::string& value)
{
    changeLibraryParams({ { name, value } });
}

void LibrarySettings::changeLibraryParams(const std::vector<std::pair<std::string, std::string>>& changes)
{
    std::lock_guard lock(m_state.mutex);
    Store::Transaction tx(*m_state.store);
    // Checked together with what is stored now (inside the write transaction).
    Params check;
    applyValues(check, m_state.store->libraryParams());
    applyValues(check, changes); // throws AnalysisError on a bad name or value
    check.validate();
    for (const auto& [name, value] : changes)
        m_state.store->setLibraryParam(name, value);
    tx.commit();
}

void LibrarySettings::setClipOverrides(std::int64_t id, const NameValues& o)
{
    Params check = clipParams(m_state, id);
    applyValues(check, o); // throws AnalysisError on a bad name or value
    check.validate();
    std::lock_guard lock(m_state.mutex);
    Store::Transaction tx(*m_state.store);
    m_state.store->setClipOverrides(id, o);
    tx.commit();
}

void LibrarySettings::setClipParam(
    std::int64_t id, const std::string& name, const std::optional<std::string>& value)
{
    if (value) {
        Params check = clipParams(m_state, id);
        check.set(name, *value); // throws AnalysisError on a bad name or value
        check.validate();
    }
    std::lock_guard lock(m_state.mutex);
    Store::Transaction tx(*m_state.store);
    if (!m_state.store->clip(id))
        throw LibraryError("no clip with id " + std::to_string(id));
    m_state.store->setClipParam(id, name, value);
    tx.commit();
}

void LibrarySettings::changeClipParams(std::int64_t id, const NameValues& changes)
{
    std::lock_guard lock(m_state.mutex);
    Store::Transaction tx(*m_state.store);
    if (!m_state.store->clip(id))
        throw LibraryError("no clip with id " + std::to_string(id));
    // Checked with what is stored now, inside the write transaction.
    Params check = m_state.paramsFor(*m_state.store, id);
    applyValues(check, changes); // throws AnalysisError on a bad name or value
    check.validate();
    for (const auto& [name, value] : changes)
        m_state.store->setClipParam(id, name, value);
    tx.commit();
}

std::optional<std::vector<unsigned char>> Thumbnails::thumbnail(
    std::int64_t id, int frame, int size) const
{
    std::lock_guard lock(m_state.mutex);
    return m_state.withCache(*m_state.store, [&] { return m_state.store->thumbnail(id, frame, size); });
}

void Thumbnails::storeThumbnail(
    std::int64_t id, int frame, int size, const std::vector<unsigned char>& png)
{
    std::lock_guard lock(m_state.mutex);
    m_state.withCache(*m_state.store, [&] { m_state.store->storeThumbnail(id, frame, size, png); });
}

std::optional<ClipRow> ClipFiles::clipByPath(const std::string& relPath) const
{
    std::int64_t id = 0;
    {
        std::lock_guard lock(m_state.mutex);
        for (const StoredClip& c : m_state.store->clips())
            if (c.relPath == relPath)
                id = c.id;
    }
    return id ? m_state.clipRow(id) : std::nullopt;
}

void ClipFiles::setEdits(std::int64_t id, const KeyposeEdits& edits)
{
    std::lock_guard lock(m_state.mutex);
    Store::Transaction tx(*m_state.store);
    m_state.store->replaceEdits(id, edits);
    tx.commit();
}

void ClipFiles::exportEdits(std::int64_t id, const std::string& sidecar) const
{
    std::optional<StoredClip> c;
    KeyposeEdits e;
    {
        std::lock_guard lock(m_state.mutex);
        c = m_state.store->clip(id);
        if (!c)
            throw LibraryError("no clip with id " + std::to_string(id));
        e = m_state.store->edits(id);
    }
    const std::string path = sidecar.empty() ? sidecarPath(m_state.clipPath(c->relPath)) : sidecar;
    saveEdits(path, fs::path(c->relPath).filename().string(), e);
}

bool ClipFiles::forget(std::int64_t id)
{
    std::lock_guard lock(m_state.mutex);
    const bool done = m_state.withCache(*m_state.store, [&] {
        Store::Transaction tx(*m_state.store);
        const auto c = m_state.store->clip(id);
        if (!c || !c->missing)
            return false;
        m_state.store->deleteClip(id);
        tx.commit();
        return true;
    });
    if (done)
        m_state.localWrites++;
    return done;
}

} // namespace keypose::library
