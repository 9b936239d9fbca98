// The SQLite implementation of the library's Store (store.h): every SQL statement of the
// library lives in its units — the schemas and migrations (sqlite_schema.cpp), opening,
// repairing and transactions (sqlite_store.cpp), the queries of library.db
// (sqlite_store_user.cpp) and of cache.db (sqlite_store_cache.cpp). library.db holds what the
// user owns, cache.db (attached as `cache`) what can be rebuilt. The connection stays inside.
#pragma once

#include "core/library/store.h"

#include <cstdint>
#include <string>

struct sqlite3;

namespace keypose::library {

class SqliteStore final : public Store {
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
    explicit SqliteStore(const std::string& dbDir, CacheCheck cacheCheck = CacheCheck::Quick);
    ~SqliteStore() override;
    SqliteStore(const SqliteStore&) = delete;
    SqliteStore& operator=(const SqliteStore&) = delete;

    // The first schema (version 1), kept as history; tests create a v1 file with it.
    static const char* libraryDdlV1();
    // The v1→v2 migration, kept as history; tests build a v2 file with both.
    static const char* libraryMigrationV1toV2();
    // The v2→v3 migration, kept as history; tests build a v3 file with the three.
    static const char* libraryMigrationV2toV3();
    // The v3→v4 migration, kept as history; tests build a v4 file with the four.
    static const char* libraryMigrationV3toV4();

    // ClipStore
    std::vector<StoredClip> clips() const override;
    std::optional<StoredClip> clip(std::int64_t id) const override;
    std::int64_t insertClip(const StoredClip& c) override;
    void updateClip(const StoredClip& c) override;
    void setMissing(std::int64_t id, bool missing) override;
    void setNote(std::int64_t id, const std::string& note) override;
    void setRating(std::int64_t id, int rating) override;
    void setLabel(std::int64_t id, const std::string& label) override;
    bool addTag(std::int64_t id, const std::string& tag) override;
    bool removeTag(std::int64_t id, const std::string& tag) override;
    std::vector<std::string> tags(std::int64_t id) const override;
    std::map<std::int64_t, std::vector<std::string>> allTags() const override;
    std::vector<std::int64_t> clipsWithTruth() const override;
    bool hasTruth(std::int64_t id) const override;
    void deleteClip(std::int64_t id) override;

    // UserDataStore
    std::string meta(const std::string& key) const override;
    void setMeta(const std::string& key, const std::string& value) override;
    KeyposeEdits edits(std::int64_t id) const override;
    std::map<std::int64_t, KeyposeEdits> allEdits() const override;
    void replaceEdits(std::int64_t id, const KeyposeEdits& edits) override;
    void setOverride(std::int64_t id, int frame, std::optional<bool> keypose,
        std::int64_t changedAtMs) override;
    void clearEdits(std::int64_t id) override;
    std::int64_t generation() const override;
    std::int64_t ownChanges() const override { return m_ownChanges; }
    NameValues libraryParams() const override;
    void setLibraryParams(const NameValues& values) override;
    void setLibraryParam(const std::string& name, const std::string& value) override;
    NameValues clipOverrides(std::int64_t id) const override;
    void setClipOverrides(std::int64_t id, const NameValues& values) override;
    void setClipParam(std::int64_t id, const std::string& name,
        const std::optional<std::string>& value) override;
    std::optional<std::string> truthDocument(std::int64_t id) const override;
    void replaceTruth(std::int64_t id, const std::optional<std::string>& document) override;

    // CacheStore
    std::map<std::int64_t, CacheEntry> cacheEntries() const override;
    void storeResult(const CacheEntry& entry, const std::vector<std::uint8_t>& analysisBlob,
        const StoredDescriptors& descriptors) override;
    std::optional<std::vector<std::uint8_t>> analysisBlob(
        std::int64_t id, const std::string& inputKey) const override;
    std::vector<StoredDescriptors> descriptors() const override;
    void addDescriptors(const StoredDescriptors& d) override;
    void dropCache(std::int64_t id) override;
    void dropCacheExcept(const std::vector<std::int64_t>& keep) override;
    std::int64_t cacheDataVersion() const override; // PRAGMA cache.data_version
    std::optional<std::vector<unsigned char>> thumbnail(
        std::int64_t id, int frame, int size) const override;
    void storeThumbnail(std::int64_t id, int frame, int size,
        const std::vector<unsigned char>& png) override;
    // SQLITE_CORRUPT or SQLITE_NOTADB, and cache.db fails quick_check.
    bool cacheDamaged(const std::exception& error) const override;
    // Detaches cache.db, removes it (unless another process already made a new one) and
    // attaches a new one.
    void rebuildCache(const std::string& why) override;

protected:
    friend class PgStore; // its local cache's transactions go beside the server's
    // A read-only library.db is refused here, before anything is tried.
    void beginWrite() override;
    // Adds the transaction's increase of generation() to ownChanges(): under BEGIN IMMEDIATE
    // nobody else writes, so the whole increase is this connection's own.
    void commitWrite() override;
    void rollbackWrite() noexcept override;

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
    std::int64_t m_writeGeneration = 0; // generation() at beginWrite
    std::string m_libraryPath;
    std::string m_cachePath;
    unsigned long m_cacheInode = 0; // of the cache.db attached (0: a temporary cache)
};

} // namespace keypose::library
