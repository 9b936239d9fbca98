// An in-memory Store (core/library/store.h) for tests: plain maps, no SQL, a transaction that
// restores a copy when rolled back. A second implementation of the interface, so that the parts
// (scanner, pose index) can be run without SQLite and SqliteStore compared with it.
#pragma once

#include "core/library/store.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace keypose::library::fake {

class MemoryStore final : public Store {
public:
    // ClipStore
    std::vector<StoredClip> clips() const override
    {
        std::vector<StoredClip> out;
        for (const auto& [id, c] : m.clips)
            out.push_back(c);
        std::sort(out.begin(), out.end(),
            [](const StoredClip& a, const StoredClip& b) { return a.relPath < b.relPath; });
        return out;
    }
    std::optional<StoredClip> clip(std::int64_t id) const override
    {
        auto it = m.clips.find(id);
        return it == m.clips.end() ? std::nullopt : std::optional<StoredClip>(it->second);
    }
    std::int64_t insertClip(const StoredClip& c) override
    {
        requireWrite();
        for (const auto& [id, other] : m.clips)
            if (other.relPath == c.relPath)
                throw std::runtime_error("UNIQUE constraint failed: clips.rel_path");
        const std::int64_t id = m.clips.empty() ? 1 : m.clips.rbegin()->first + 1;
        StoredClip s = c;
        s.id = id;
        m.clips[id] = s;
        return id;
    }
    void updateClip(const StoredClip& c) override
    {
        requireWrite();
        StoredClip& s = m.clips.at(c.id);
        const std::string note = s.note;
        s = c;
        s.note = note;
    }
    void setMissing(std::int64_t id, bool missing) override { at(id).missing = missing; }
    void setNote(std::int64_t id, const std::string& note) override { at(id).note = note; }
    void setRating(std::int64_t id, int rating) override { at(id).rating = rating; }
    void setLabel(std::int64_t id, const std::string& label) override { at(id).label = label; }
    bool addTag(std::int64_t id, const std::string& tag) override
    {
        auto& tags = m.tags[id];
        for (const std::string& t : tags)
            if (same(t, tag))
                return false;
        tags.push_back(tag);
        return true;
    }
    bool removeTag(std::int64_t id, const std::string& tag) override
    {
        auto& tags = m.tags[id];
        return std::erase_if(tags, [&](const std::string& t) { return same(t, tag); }) > 0;
    }
    std::vector<std::string> tags(std::int64_t id) const override
    {
        auto it = m.tags.find(id);
        return it == m.tags.end() ? std::vector<std::string>() : it->second;
    }
    std::map<std::int64_t, std::vector<std::string>> allTags() const override { return m.tags; }
    std::vector<std::int64_t> clipsWithTruth() const override
    {
        std::vector<std::int64_t> out;
        for (const auto& [id, t] : m.truth)
            out.push_back(id);
        return out;
    }
    bool hasTruth(std::int64_t id) const override { return m.truth.count(id) > 0; }
    void deleteClip(std::int64_t id) override
    {
        requireWrite();
        m.clips.erase(id);
        m.edits.erase(id);
        m.tags.erase(id);
        m.truth.erase(id);
        dropCache(id);
    }

    // UserDataStore
    std::string meta(const std::string& key) const override
    {
        auto it = m.meta.find(key);
        return it == m.meta.end() ? std::string() : it->second;
    }
    void setMeta(const std::string& key, const std::string& value) override
    {
        m.meta[key] = value;
    }
    KeyposeEdits edits(std::int64_t id) const override
    {
        auto it = m.edits.find(id);
        return it == m.edits.end() ? KeyposeEdits {} : it->second;
    }
    std::map<std::int64_t, KeyposeEdits> allEdits() const override
    {
        std::map<std::int64_t, KeyposeEdits> out;
        for (const auto& [id, e] : m.edits)
            if (!e.empty())
                out[id] = e;
        return out;
    }
    void replaceEdits(std::int64_t id, const KeyposeEdits& edits) override
    {
        requireWrite();
        m.edits[id] = edits;
    }
    void setOverride(std::int64_t id, int frame, std::optional<bool> keypose,
        std::int64_t /*changedAtMs*/) override
    {
        requireWrite();
        if (keypose)
            m.edits[id].overrides[frame] = *keypose;
        else
            m.edits[id].overrides.erase(frame);
    }
    void clearEdits(std::int64_t id) override { m.edits.erase(id); }
    std::int64_t generation() const override { return m.generation; }
    std::int64_t ownChanges() const override { return m.generation; }
    NameValues libraryParams() const override { return m.libraryParams; }
    void setLibraryParams(const NameValues& values) override { m.libraryParams = values; }
    void setLibraryParam(const std::string& name, const std::string& value) override
    {
        set(m.libraryParams, name, value);
    }
    NameValues clipOverrides(std::int64_t id) const override
    {
        auto it = m.clipParams.find(id);
        return it == m.clipParams.end() ? NameValues() : it->second;
    }
    void setClipOverrides(std::int64_t id, const NameValues& values) override
    {
        m.clipParams[id] = values;
    }
    void setClipParam(std::int64_t id, const std::string& name,
        const std::optional<std::string>& value) override
    {
        if (value)
            set(m.clipParams[id], name, *value);
        else
            std::erase_if(m.clipParams[id], [&](const auto& nv) { return nv.first == name; });
    }
    std::optional<std::string> truthDocument(std::int64_t id) const override
    {
        auto it = m.truth.find(id);
        return it == m.truth.end() ? std::nullopt : std::optional<std::string>(it->second);
    }
    void replaceTruth(std::int64_t id, const std::optional<std::string>& document) override
    {
        if (document)
            m.truth[id] = *document;
        else
            m.truth.erase(id);
    }

    // CacheStore
    std::map<std::int64_t, CacheEntry> cacheEntries() const override { return m.cache; }
    void storeResult(const CacheEntry& entry, const std::vector<std::uint8_t>& blob,
        const StoredDescriptors& descriptors) override
    {
        m.cache[entry.clipId] = entry;
        m.blobs[entry.clipId] = { entry.inputKey, blob };
        m.descriptors[entry.clipId] = descriptors;
    }
    std::optional<std::vector<std::uint8_t>> analysisBlob(
        std::int64_t id, const std::string& inputKey) const override
    {
        auto it = m.blobs.find(id);
        if (it == m.blobs.end() || it->second.first != inputKey)
            return std::nullopt;
        return it->second.second;
    }
    std::vector<StoredDescriptors> descriptors() const override
    {
        std::vector<StoredDescriptors> out;
        for (const auto& [id, d] : m.descriptors)
            out.push_back(d);
        return out;
    }
    void addDescriptors(const StoredDescriptors& d) override
    {
        StoredDescriptors& s = m.descriptors[d.clipId];
        s.clipId = d.clipId;
        const size_t n = s.values.size() / std::max<size_t>(1, s.frames.size());
        for (size_t i = 0; i < d.frames.size(); ++i) {
            s.frames.push_back(d.frames[i]);
            s.values.insert(
                s.values.end(), d.values.begin() + i * n, d.values.begin() + (i + 1) * n);
        }
        ++m.cacheVersion;
    }
    void dropCache(std::int64_t id) override
    {
        m.cache.erase(id);
        m.blobs.erase(id);
        m.descriptors.erase(id);
    }
    void dropCacheExcept(const std::vector<std::int64_t>& keep) override
    {
        std::erase_if(m.cache, [&](const auto& e) { return !kept(keep, e.first); });
        std::erase_if(m.blobs, [&](const auto& e) { return !kept(keep, e.first); });
        std::erase_if(m.descriptors, [&](const auto& e) { return !kept(keep, e.first); });
    }
    std::int64_t cacheDataVersion() const override { return m.cacheVersion; }
    std::optional<std::vector<unsigned char>> thumbnail(
        std::int64_t id, int frame, int size) const override
    {
        auto it = m.thumbnails.find({ id, frame, size });
        return it == m.thumbnails.end() ? std::nullopt
                                        : std::optional<std::vector<unsigned char>>(it->second);
    }
    void storeThumbnail(std::int64_t id, int frame, int size,
        const std::vector<unsigned char>& png) override
    {
        m.thumbnails[{ id, frame, size }] = png;
    }
    bool cacheDamaged(const std::exception&) const override { return false; }
    void rebuildCache(const std::string&) override { }

    int transactions = 0; // committed

protected:
    void beginWrite() override
    {
        if (m_inWrite)
            throw std::runtime_error("cannot start a transaction within a transaction");
        m_saved = m;
        m_inWrite = true;
    }
    void commitWrite() override
    {
        m_inWrite = false;
        ++m.generation;
        ++transactions;
    }
    void rollbackWrite() noexcept override
    {
        if (m_inWrite)
            m = m_saved;
        m_inWrite = false;
    }

private:
    struct Data {
        std::map<std::int64_t, StoredClip> clips;
        std::map<std::int64_t, std::vector<std::string>> tags;
        std::map<std::int64_t, std::string> truth;
        std::map<std::string, std::string> meta;
        std::map<std::int64_t, KeyposeEdits> edits;
        NameValues libraryParams;
        std::map<std::int64_t, NameValues> clipParams;
        std::map<std::int64_t, CacheEntry> cache;
        std::map<std::int64_t, std::pair<std::string, std::vector<std::uint8_t>>> blobs;
        std::map<std::int64_t, StoredDescriptors> descriptors;
        std::map<std::tuple<std::int64_t, int, int>, std::vector<unsigned char>> thumbnails;
        std::int64_t generation = 0;
        std::int64_t cacheVersion = 0;
    };
    // The identity writes of the scanner must run inside a transaction, as SQLite's would.
    void requireWrite() const
    {
        if (!m_inWrite)
            throw std::runtime_error("identity write outside a transaction");
    }
    StoredClip& at(std::int64_t id) { return m.clips.at(id); }
    static bool same(const std::string& a, const std::string& b)
    {
        return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](char x, char y) {
            return std::tolower(static_cast<unsigned char>(x))
                == std::tolower(static_cast<unsigned char>(y));
        });
    }
    static void set(NameValues& values, const std::string& name, const std::string& value)
    {
        for (auto& [n, v] : values)
            if (n == name) {
                v = value;
                return;
            }
        values.emplace_back(name, value);
    }
    static bool kept(const std::vector<std::int64_t>& keep, std::int64_t id)
    {
        return std::find(keep.begin(), keep.end(), id) != keep.end();
    }

    Data m;
    Data m_saved;
    bool m_inWrite = false;
};

} // namespace keypose::library::fake
