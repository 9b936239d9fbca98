// The library's storage seen through interfaces, one per area (docs/library.md "Parts"): clip
// identities and curating, the user's other data (edits, parameters, ground truth, meta), and
// the disposable cache (analyses, pose descriptors, thumbnails). `Store` is all three plus
// write transactions. SqliteStore (sqlite_store.h) holds every SQLite statement; PgStore
// (pg_store.h, issue 20) keeps clips and user data on a PostgreSQL server, its cache local.
// No implementation hands out its connection.
#pragma once

#include "core/keypose/edits.h"

#include <cstdint>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace keypose::library {

using NameValues = std::vector<std::pair<std::string, std::string>>;

struct StoredClip { // library.db: one clip's identity
    std::int64_t id = 0;
    std::string relPath;
    std::string format;
    std::int64_t size = 0;
    std::int64_t mtimeNs = 0;
    std::string contentHash; // 32 hex digits, XXH3-128 of the whole motion file
    bool missing = false;
    std::string note;
    int rating = 0; // 0–5 (schema 5)
    std::string label = "none"; // labelName() of the colour label (schema 5)
};

struct CacheEntry { // cache.db: what the last analysis of a clip found
    std::int64_t clipId = 0;
    std::string inputKey; // content hash + skeleton file + parameters + analysis version
    int frames = 0;
    double fps = 0;
    int joints = 0;
    std::string layout;
    std::vector<int> automatic; // automatic keyposes
    std::string problem; // non-empty: the clip failed with this error
};

struct StoredDescriptors { // cache.db: pose descriptors of one clip's candidate frames
    std::int64_t clipId = 0;
    std::vector<int> frames;
    std::vector<float> values; // kDescriptorSize floats per frame
};

// library.db: clip identities (path, size, time, content hash) and their curating. Writes run
// within the caller's Store::Transaction.
class ClipStore {
public:
    virtual ~ClipStore() = default;
    virtual std::vector<StoredClip> clips() const = 0; // by relPath
    virtual std::optional<StoredClip> clip(std::int64_t id) const = 0;
    virtual std::int64_t insertClip(const StoredClip& c) = 0;
    virtual void updateClip(const StoredClip& c) = 0; // every column but note
    virtual void setMissing(std::int64_t id, bool missing) = 0;
    virtual void setNote(std::int64_t id, const std::string& note) = 0;
    // Curating (schema 5), one row each.
    virtual void setRating(std::int64_t id, int rating) = 0;
    virtual void setLabel(std::int64_t id, const std::string& label) = 0; // a labelName()
    // Inserts the tag unless the clip has it in any case (NOCASE); true when a row was added.
    virtual bool addTag(std::int64_t id, const std::string& tag) = 0;
    virtual bool removeTag(std::int64_t id, const std::string& tag) = 0; // true when a row went
    virtual std::vector<std::string> tags(std::int64_t id) const = 0; // sorted without case
    virtual std::map<std::int64_t, std::vector<std::string>> allTags() const = 0;
    virtual std::vector<std::int64_t> clipsWithTruth() const = 0;
    virtual bool hasTruth(std::int64_t id) const = 0; // without reading the document
    // Edits and overrides go with it (foreign keys), and its cache entries.
    virtual void deleteClip(std::int64_t id) = 0;
};

// library.db: what the user made besides identities — meta, edits, parameters, ground truth.
class UserDataStore {
public:
    virtual ~UserDataStore() = default;
    virtual std::string meta(const std::string& key) const = 0;
    virtual void setMeta(const std::string& key, const std::string& value) = 0;

    virtual KeyposeEdits edits(std::int64_t id) const = 0;
    virtual std::map<std::int64_t, KeyposeEdits> allEdits() const = 0;
    // Replaces the whole set: only for a sidecar imported into a new clip (within the caller's
    // transaction). Every other edit is setOverride / clearEdits.
    virtual void replaceEdits(std::int64_t id, const KeyposeEdits& edits) = 0;
    // One frame's override as that row alone (upsert or delete), stamped `changedAtMs` (ms
    // since 1970 UTC); within the caller's transaction.
    virtual void setOverride(
        std::int64_t id, int frame, std::optional<bool> keypose, std::int64_t changedAtMs) = 0;
    virtual void clearEdits(std::int64_t id) = 0; // one statement
    // Bumped on every commit of user data by any connection (schema 4 triggers).
    virtual std::int64_t generation() const = 0;
    // How much of generation() this connection's own committed transactions added.
    virtual std::int64_t ownChanges() const = 0;

    virtual NameValues libraryParams() const = 0;
    virtual void setLibraryParams(const NameValues& values) = 0; // replaces the set
    virtual void setLibraryParam(const std::string& name, const std::string& value) = 0;
    virtual NameValues clipOverrides(std::int64_t id) const = 0;
    virtual void setClipOverrides(std::int64_t id, const NameValues& values) = 0; // the set
    // One override row of a clip (nullopt deletes it).
    virtual void setClipParam(
        std::int64_t id, const std::string& name, const std::optional<std::string>& value) = 0;

    // Ground truth (schema 3): the clip's truth document (docs/formats.md), or nullopt.
    virtual std::optional<std::string> truthDocument(std::int64_t id) const = 0;
    // nullopt deletes it; within the caller's transaction.
    virtual void replaceTruth(std::int64_t id, const std::optional<std::string>& document) = 0;
};

// cache.db: disposable results. Any of it may be dropped and rebuilt (cacheDamaged).
class CacheStore {
public:
    virtual ~CacheStore() = default;
    virtual std::map<std::int64_t, CacheEntry> cacheEntries() const = 0;
    virtual void storeResult(const CacheEntry& entry,
        const std::vector<std::uint8_t>& analysisBlob, const StoredDescriptors& descriptors) = 0;
    // The serialised Analysis when the entry's key matches, else nullopt.
    virtual std::optional<std::vector<std::uint8_t>> analysisBlob(
        std::int64_t id, const std::string& inputKey) const = 0;
    virtual std::vector<StoredDescriptors> descriptors() const = 0;
    // Adds (or replaces) descriptors of some frames of a clip beside those stored.
    virtual void addDescriptors(const StoredDescriptors& d) = 0;
    virtual void dropCache(std::int64_t id) = 0;
    virtual void dropCacheExcept(const std::vector<std::int64_t>& keep) = 0;
    // A number that changes when another connection commits to the cache (0 when unknown).
    virtual std::int64_t cacheDataVersion() const = 0;

    virtual std::optional<std::vector<unsigned char>> thumbnail(
        std::int64_t id, int frame, int size) const = 0;
    virtual void storeThumbnail(
        std::int64_t id, int frame, int size, const std::vector<unsigned char>& png) = 0;

    // True when `error` (thrown by a method above) is the cache's damage (never library.db's).
    virtual bool cacheDamaged(const std::exception& error) const = 0;
    // Drops the damaged cache and starts a new one; one line on stderr. Outside any
    // transaction (rolls back one).
    virtual void rebuildCache(const std::string& why) = 0;
};

// The three areas over one connection, with write transactions across them.
class Store : public ClipStore, public UserDataStore, public CacheStore {
public:
    // BEGIN IMMEDIATE … COMMIT over both databases; rolled back when destroyed uncommitted.
    class Transaction {
    public:
        explicit Transaction(Store& store)
            : m_store(store)
        {
            store.beginWrite();
        }
        ~Transaction()
        {
            if (!m_done)
                m_store.rollbackWrite();
        }
        Transaction(const Transaction&) = delete;
        Transaction& operator=(const Transaction&) = delete;
        void commit()
        {
            m_store.commitWrite();
            m_done = true;
        }

    private:
        Store& m_store;
        bool m_done = false;
    };

protected:
    // One write transaction at a time per connection (a second begin is an error).
    virtual void beginWrite() = 0;
    virtual void commitWrite() = 0;
    virtual void rollbackWrite() noexcept = 0;
};

} // namespace keypose::library
