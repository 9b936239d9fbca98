// Every SQL statement of the library lives here: the schemas (library.db: what the user owns;
// cache.db: disposable), their migrations, and one method per query. A server backend
// (PostgreSQL, docs/library.md) would be a second implementation of this class.
#pragma once

#include "core/keypose/edits.h"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

struct sqlite3;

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

class Store {
public:
    static constexpr int kLibraryVersion = 5; // library.db schema (PRAGMA user_version)
    static constexpr int kCacheVersion = 1; // cache.db schema; another value: rebuilt
    // PRAGMA application_id of library.db: 'KPSE'. A file with another id is not ours and is
    // never written; id 0 with our `meta` and `clips` tables is a Keypose file from before v4.
    static constexpr std::int32_t kLibraryApplicationId = 0x4B505345;
    // PRAGMA application_id of cache.db: 'KPSC' (id 0 with our tables: a cache before v4).
    static constexpr std::int32_t kCacheApplicationId = 0x4B505343;

    // How much of cache.db is checked at open: its header, version and size (fast), or every
    // page too (PRAGMA quick_check; the indexer's connection).
    enum class CacheCheck { Quick, Full };
    // Opens library.db and cache.db in `dbDir` (which must exist); creates library.db
    // atomically. Busy or locked: waits, retries, then LibraryError "…the library is busy…".
    // library.db damaged (a corruption verdict only): moved aside under a unique name,
    // LibraryError thrown. Not a Keypose library: LibraryError, the file untouched.
    // cache.db damaged, missing, foreign, of another version or not a file: rebuilt.
    explicit Store(const std::string& dbDir, CacheCheck cacheCheck = CacheCheck::Quick);
    ~Store();
    Store(const Store&) = delete;
    Store& operator=(const Store&) = delete;

    // The first schema (version 1), kept as history; tests create a v1 file with it.
    static const char* libraryDdlV1();
    // The v1→v2 migration, kept as history; tests build a v2 file with both.
    static const char* libraryMigrationV1toV2();
    // The v2→v3 migration, kept as history; tests build a v3 file with the three.
    static const char* libraryMigrationV2toV3();
    // The v3→v4 migration, kept as history; tests build a v4 file with the four.
    static const char* libraryMigrationV3toV4();

    // BEGIN IMMEDIATE … COMMIT over both files; rolled back when destroyed uncommitted.
    class Transaction {
    public:
        explicit Transaction(Store& store);
        ~Transaction();
        void commit();

    private:
        Store& m_store;
        std::int64_t m_generation = 0;  // at BEGIN: what commit() adds to ownChanges()
        bool m_done = false;
    };

    std::string meta(const std::string& key) const;
    void setMeta(const std::string& key, const std::string& value);

    std::vector<StoredClip> clips() const; // by relPath
    std::optional<StoredClip> clip(std::int64_t id) const;
    std::int64_t insertClip(const StoredClip& c);
    void updateClip(const StoredClip& c); // every column but note
    void setMissing(std::int64_t id, bool missing);
    void setNote(std::int64_t id, const std::string& note);
    // Curating (schema 5), one row each, within the caller's transaction.
    void setRating(std::int64_t id, int rating);
    void setLabel(std::int64_t id, const std::string& label); // a labelName()
    // Inserts the tag unless the clip has it in any case (NOCASE); true when a row was added.
    bool addTag(std::int64_t id, const std::string& tag);
    bool removeTag(std::int64_t id, const std::string& tag); // true when a row went
    std::vector<std::string> tags(std::int64_t id) const; // sorted without regard to case
    std::map<std::int64_t, std::vector<std::string>> allTags() const;
    std::vector<std::int64_t> clipsWithTruth() const;
    bool hasTruth(std::int64_t id) const; // without reading the document
    void deleteClip(std::int64_t id); // edits and overrides go with it (foreign keys)

    KeyposeEdits edits(std::int64_t id) const;
    std::map<std::int64_t, KeyposeEdits> allEdits() const;
    // Replaces the whole set: only for a sidecar imported into a new clip (within the caller's
    // transaction). Every other edit is setOverride / clearEdits.
    void replaceEdits(std::int64_t id, const KeyposeEdits& edits);
    // One frame's override as that row alone (upsert or delete), stamped `changedAtMs` (ms
    // since 1970 UTC); within the caller's transaction.
    void setOverride(
        std::int64_t id, int frame, std::optional<bool> keypose, std::int64_t changedAtMs);
    void clearEdits(std::int64_t id); // one statement
    // Bumped by triggers on every user table (schema 4): changes with any commit of user data.
    std::int64_t generation() const;
    // How much of generation() this connection's own committed transactions added: under
    // BEGIN IMMEDIATE nobody else writes, so a transaction's whole increase is its own.
    std::int64_t ownChanges() const { return m_ownChanges; }

    NameValues libraryParams() const;
    void setLibraryParams(const NameValues& values); // replaces the set
    void setLibraryParam(const std::string& name, const std::string& value); // one row
    NameValues clipOverrides(std::int64_t id) const;
    void setClipOverrides(std::int64_t id, const NameValues& values); // replaces the clip's set
    // One override row of a clip (nullopt deletes it).
    void setClipParam(
        std::int64_t id, const std::string& name, const std::optional<std::string>& value);

    std::map<std::int64_t, CacheEntry> cacheEntries() const;
    void storeResult(const CacheEntry& entry, const std::vector<std::uint8_t>& analysisBlob,
        const StoredDescriptors& descriptors);
    // The serialised Analysis when the entry's key matches, else nullopt.
    std::optional<std::vector<std::uint8_t>> analysisBlob(
        std::int64_t id, const std::string& inputKey) const;
    std::vector<StoredDescriptors> descriptors() const;
    // Adds (or replaces) descriptors of some frames of a clip beside those stored.
    void addDescriptors(const StoredDescriptors& d);
    void dropCache(std::int64_t id);
    void dropCacheExcept(const std::vector<std::int64_t>& keep);

    std::optional<std::vector<unsigned char>> thumbnail(std::int64_t id, int frame, int size) const;
    void storeThumbnail(
        std::int64_t id, int frame, int size, const std::vector<unsigned char>& png);

    // Ground truth (schema 3): the clip's truth document (docs/formats.md), or nullopt.
    std::optional<std::string> truthDocument(std::int64_t id) const;
    // nullopt deletes it; within the caller's transaction.
    void replaceTruth(std::int64_t id, const std::optional<std::string>& document);

    sqlite3* handle() const { return m_db; }

    // True when `error` (thrown by a method above) is cache.db's damage: SQLITE_CORRUPT or
    // SQLITE_NOTADB, and cache.db fails quick_check. library.db's errors are never this.
    bool cacheDamaged(const std::exception& error) const;
    // Detaches cache.db, removes it (unless another process already made a new one) and
    // attaches a new one; one line on stderr. Outside any transaction (rolls back one).
    void rebuildCache(const std::string& why);

private:
    void createLibrary(const std::string& path, bool replaceEmpty);
    bool isOurLibrary(std::int64_t applicationId);
    void openLibrary(const std::string& path);
    void migrate();
    void openCache(const std::string& path, bool fullCheck);
    void attachCache(const std::string& path);
    void exec(const char* sql);

    sqlite3* m_db = nullptr;

    std::int64_t m_ownChanges = 0;
    std::string m_libraryPath;
    std::string m_cachePath;
    unsigned long m_cacheInode = 0; // of the cache.db attached (0: a temporary cache)
};

} // namespace keypose::library
