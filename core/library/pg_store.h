// The PostgreSQL implementation of the library's Store (store.h; issue 20, docs/library.md
// "Team library (PostgreSQL)"): clip identities, curating and the user data (edits with who
// and when, ground truth, notes, parameters, meta) on a server, shared by everyone; the
// analysis cache and thumbnails stay in a local cache.db (a SqliteStore's CacheStore part in a
// per-server folder). Every SQL statement for the server lives in pg_store*.cpp (schema,
// connection and transactions in pg_store.cpp, the queries in pg_store_user.cpp). libpq C API;
// the connection stays inside. Passwords come from ~/.pgpass or the service file: they are
// never taken from an argument of ours, and a connection string shown in a message has its
// password taken out (serverName).
#pragma once

#include "core/library/store.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct pg_conn;

namespace keypose::library {

class SqliteStore;

class PgStore final : public Store {
public:
    // The server schema's version (table keypose.schema_version). A server with a newer one is
    // refused; an older one is migrated by `server init`.
    static constexpr int kServerVersion = 1;

    // Connects to `url` (a libpq connection string, URI or "service=NAME"), checks the schema,
    // and opens the local cache in `cacheParent`/server-<library id> (created). Unreachable,
    // no schema, a newer schema: LibraryError naming the server (serverName).
    PgStore(const std::string& url, const std::string& cacheParent);
    ~PgStore() override;
    PgStore(const PgStore&) = delete;
    PgStore& operator=(const PgStore&) = delete;

    // Creates (or migrates to kServerVersion) the schema `keypose` on the server, in one
    // transaction; returns a line saying what it did. A newer schema: LibraryError.
    static std::string initServer(const std::string& url);
    // The connection string as it may be shown: any password (URI user:password@ or a
    // password= keyword) replaced by "***".
    static std::string serverName(const std::string& url);
    // The server library's id (a UUID made by initServer): names the local cache folder.
    const std::string& libraryId() const { return m_libraryId; }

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

    // CacheStore: the local cache.db (SqliteStore).
    std::map<std::int64_t, CacheEntry> cacheEntries() const override;
    void storeResult(const CacheEntry& entry, const std::vector<std::uint8_t>& analysisBlob,
        const StoredDescriptors& descriptors) override;
    std::optional<std::vector<std::uint8_t>> analysisBlob(
        std::int64_t id, const std::string& inputKey) const override;
    std::vector<StoredDescriptors> descriptors() const override;
    void addDescriptors(const StoredDescriptors& d) override;
    void dropCache(std::int64_t id) override;
    void dropCacheExcept(const std::vector<std::int64_t>& keep) override;
    std::int64_t cacheDataVersion() const override;
    std::optional<std::vector<unsigned char>> thumbnail(
        std::int64_t id, int frame, int size) const override;
    void storeThumbnail(std::int64_t id, int frame, int size,
        const std::vector<unsigned char>& png) override;
    bool cacheDamaged(const std::exception& error) const override;
    void rebuildCache(const std::string& why) override;

    // One result of a statement (internal; pg_store*.cpp).
    class Result;

protected:
    // BEGIN on the server, then the row of keypose.generation taken FOR UPDATE: write
    // transactions run one at a time, as SQLite's BEGIN IMMEDIATE (no deadlock between two
    // writers' rows; the generation's increase within it is this connection's own), and the
    // local cache's transaction beside it.
    void beginWrite() override;
    void commitWrite() override; // the server's COMMIT first, then the cache's
    void rollbackWrite() noexcept override;

private:
    // Runs one statement with text parameters; a write outside a Transaction runs in its own.
    Result run(const char* sql, const std::vector<std::string>& params = {}) const;
    Result write(const char* sql, const std::vector<std::string>& params = {});
    [[noreturn]] void fail(const std::string& what, bool lost = false) const;
    void reconnectIfLost() const;

    pg_conn* m_conn = nullptr;
    std::string m_name; // serverName(url)
    std::string m_libraryId;
    std::unique_ptr<SqliteStore> m_cache;
    bool m_inWrite = false;
    std::int64_t m_ownChanges = 0;
    std::int64_t m_writeGeneration = 0;
};

} // namespace keypose::library
