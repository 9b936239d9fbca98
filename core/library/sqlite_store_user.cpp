// The queries of library.db (what the user owns): meta, clips, curating, edits, parameters,
// ground truth.
#include "core/library/sqlite_store.h"

#include "core/library/sqlite_detail.h"

#include <chrono>

namespace keypose::library {
using namespace sqlite_impl;

std::string SqliteStore::meta(const std::string& key) const
{
    Stmt s(m_db, "SELECT value FROM meta WHERE key = ?1");
    s.bind(1, key);
    return s.step() ? s.text(0) : "";
}

void SqliteStore::setMeta(const std::string& key, const std::string& value)
{
    Stmt(m_db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?1, ?2)")
        .bind(1, key)
        .bind(2, value)
        .run();
}

namespace {
constexpr const char* kClipColumns
    = "SELECT id, rel_path, format, size, mtime_ns, content_hash, missing, note, rating, label "
      "FROM clips";

StoredClip readClip(const Stmt& s)
{
    return { s.i64(0), s.text(1), s.text(2), s.i64(3), s.i64(4), s.text(5), s.i32(6) != 0,
        s.text(7), s.i32(8), s.text(9) };
}
} // namespace

std::vector<StoredClip> SqliteStore::clips() const
{
    Stmt s(m_db, (std::string(kClipColumns) + " ORDER BY rel_path").c_str());
    std::vector<StoredClip> out;
    while (s.step())
        out.push_back(readClip(s));
    return out;
}

std::optional<StoredClip> SqliteStore::clip(std::int64_t id) const
{
    Stmt s(m_db, (std::string(kClipColumns) + " WHERE id = ?1").c_str());
    s.bind(1, id);
    if (!s.step())
        return std::nullopt;
    return readClip(s);
}

std::int64_t SqliteStore::insertClip(const StoredClip& c)
{
    Stmt(m_db,
        "INSERT INTO clips(rel_path, format, size, mtime_ns, content_hash, missing, note) "
        "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7)")
        .bind(1, c.relPath)
        .bind(2, c.format)
        .bind(3, c.size)
        .bind(4, c.mtimeNs)
        .bind(5, c.contentHash)
        .bind(6, c.missing ? 1 : 0)
        .bind(7, c.note)
        .run();
    return sqlite3_last_insert_rowid(m_db);
}

void SqliteStore::updateClip(const StoredClip& c)
{
    Stmt(m_db,
        "UPDATE clips SET rel_path = ?2, format = ?3, size = ?4, mtime_ns = ?5, "
        "content_hash = ?6, missing = ?7 WHERE id = ?1")
        .bind(1, c.id)
        .bind(2, c.relPath)
        .bind(3, c.format)
        .bind(4, c.size)
        .bind(5, c.mtimeNs)
        .bind(6, c.contentHash)
        .bind(7, c.missing ? 1 : 0)
        .run();
}

void SqliteStore::setMissing(std::int64_t id, bool missing)
{
    Stmt(m_db, "UPDATE clips SET missing = ?2 WHERE id = ?1")
        .bind(1, id)
        .bind(2, missing ? 1 : 0)
        .run();
}

void SqliteStore::setNote(std::int64_t id, const std::string& note)
{
    Stmt(m_db, "UPDATE clips SET note = ?2 WHERE id = ?1").bind(1, id).bind(2, note).run();
}

void SqliteStore::setRating(std::int64_t id, int rating)
{
    Stmt(m_db, "UPDATE clips SET rating = ?2 WHERE id = ?1").bind(1, id).bind(2, rating).run();
}

void SqliteStore::setLabel(std::int64_t id, const std::string& label)
{
    Stmt(m_db, "UPDATE clips SET label = ?2 WHERE id = ?1").bind(1, id).bind(2, label).run();
}

bool SqliteStore::addTag(std::int64_t id, const std::string& tag)
{
    Stmt(m_db, "INSERT OR IGNORE INTO tags(clip_id, tag) VALUES(?1, ?2)")
        .bind(1, id)
        .bind(2, tag)
        .run();
    return sqlite3_changes(m_db) > 0;
}

bool SqliteStore::removeTag(std::int64_t id, const std::string& tag)
{
    Stmt(m_db, "DELETE FROM tags WHERE clip_id = ?1 AND tag = ?2").bind(1, id).bind(2, tag).run();
    return sqlite3_changes(m_db) > 0;
}

std::vector<std::string> SqliteStore::tags(std::int64_t id) const
{
    Stmt s(m_db, "SELECT tag FROM tags WHERE clip_id = ?1 ORDER BY tag");
    s.bind(1, id);
    std::vector<std::string> out;
    while (s.step())
        out.push_back(s.text(0));
    return out;
}

std::map<std::int64_t, std::vector<std::string>> SqliteStore::allTags() const
{
    Stmt s(m_db, "SELECT clip_id, tag FROM tags ORDER BY clip_id, tag");
    std::map<std::int64_t, std::vector<std::string>> out;
    while (s.step())
        out[s.i64(0)].push_back(s.text(1));
    return out;
}

std::vector<std::int64_t> SqliteStore::clipsWithTruth() const
{
    Stmt s(m_db, "SELECT clip_id FROM truth ORDER BY clip_id");
    std::vector<std::int64_t> out;
    while (s.step())
        out.push_back(s.i64(0));
    return out;
}

bool SqliteStore::hasTruth(std::int64_t id) const
{
    Stmt s(m_db, "SELECT 1 FROM truth WHERE clip_id = ?1");
    s.bind(1, id);
    return s.step();
}

void SqliteStore::deleteClip(std::int64_t id)
{
    Stmt(m_db, "DELETE FROM clips WHERE id = ?1").bind(1, id).run();
    dropCache(id);
}

KeyposeEdits SqliteStore::edits(std::int64_t id) const
{
    Stmt s(m_db, "SELECT frame, keypose FROM edits WHERE clip_id = ?1");
    s.bind(1, id);
    KeyposeEdits e;
    while (s.step())
        e.overrides[s.i32(0)] = s.i32(1) != 0;
    return e;
}

std::map<std::int64_t, KeyposeEdits> SqliteStore::allEdits() const
{
    Stmt s(m_db, "SELECT clip_id, frame, keypose FROM edits");
    std::map<std::int64_t, KeyposeEdits> out;
    while (s.step())
        out[s.i64(0)].overrides[s.i32(1)] = s.i32(2) != 0;
    return out;
}

void SqliteStore::replaceEdits(std::int64_t id, const KeyposeEdits& edits)
{
    const std::int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::system_clock::now().time_since_epoch())
                                 .count();
    Stmt(m_db, "DELETE FROM edits WHERE clip_id = ?1").bind(1, id).run();
    Stmt ins(m_db, "INSERT INTO edits(clip_id, frame, keypose, changed_at) VALUES(?1, ?2, ?3, ?4)");
    for (const auto& [frame, on] : edits.overrides)
        ins.bind(1, id).bind(2, frame).bind(3, on ? 1 : 0).bind(4, now).run();
}

void SqliteStore::setOverride(
    std::int64_t id, int frame, std::optional<bool> keypose, std::int64_t changedAtMs)
{
    if (!keypose) {
        Stmt(m_db, "DELETE FROM edits WHERE clip_id = ?1 AND frame = ?2")
            .bind(1, id)
            .bind(2, frame)
            .run();
        return;
    }
    Stmt(m_db,
        "INSERT INTO edits(clip_id, frame, keypose, changed_at) VALUES(?1, ?2, ?3, ?4) "
        "ON CONFLICT(clip_id, frame) DO UPDATE SET keypose = excluded.keypose, "
        "changed_at = excluded.changed_at")
        .bind(1, id)
        .bind(2, frame)
        .bind(3, *keypose ? 1 : 0)
        .bind(4, changedAtMs)
        .run();
}

void SqliteStore::clearEdits(std::int64_t id)
{
    Stmt(m_db, "DELETE FROM edits WHERE clip_id = ?1").bind(1, id).run();
}

std::int64_t SqliteStore::generation() const
{
    Stmt s(m_db, "SELECT value FROM generation WHERE id = 1");
    return s.step() ? s.i64(0) : 0;
}

NameValues SqliteStore::libraryParams() const
{
    Stmt s(m_db, "SELECT name, value FROM library_params ORDER BY name");
    NameValues out;
    while (s.step())
        out.emplace_back(s.text(0), s.text(1));
    return out;
}

void SqliteStore::setLibraryParams(const NameValues& values)
{
    exec("DELETE FROM library_params");
    Stmt ins(m_db, "INSERT OR REPLACE INTO library_params(name, value) VALUES(?1, ?2)");
    for (const auto& [n, v] : values)
        ins.bind(1, n).bind(2, v).run();
}

void SqliteStore::setLibraryParam(const std::string& name, const std::string& value)
{
    Stmt(m_db, "INSERT OR REPLACE INTO library_params(name, value) VALUES(?1, ?2)")
        .bind(1, name)
        .bind(2, value)
        .run();
}

NameValues SqliteStore::clipOverrides(std::int64_t id) const
{
    Stmt s(m_db, "SELECT name, value FROM clip_params WHERE clip_id = ?1 ORDER BY name");
    s.bind(1, id);
    NameValues out;
    while (s.step())
        out.emplace_back(s.text(0), s.text(1));
    return out;
}

void SqliteStore::setClipParam(
    std::int64_t id, const std::string& name, const std::optional<std::string>& value)
{
    if (!value) {
        Stmt(m_db, "DELETE FROM clip_params WHERE clip_id = ?1 AND name = ?2")
            .bind(1, id)
            .bind(2, name)
            .run();
        return;
    }
    Stmt(m_db, "INSERT OR REPLACE INTO clip_params(clip_id, name, value) VALUES(?1, ?2, ?3)")
        .bind(1, id)
        .bind(2, name)
        .bind(3, *value)
        .run();
}

void SqliteStore::setClipOverrides(std::int64_t id, const NameValues& values)
{
    Stmt(m_db, "DELETE FROM clip_params WHERE clip_id = ?1").bind(1, id).run();
    Stmt ins(m_db, "INSERT OR REPLACE INTO clip_params(clip_id, name, value) VALUES(?1, ?2, ?3)");
    for (const auto& [n, v] : values)
        ins.bind(1, id).bind(2, n).bind(3, v).run();
}

std::optional<std::string> SqliteStore::truthDocument(std::int64_t id) const
{
    Stmt s(m_db, "SELECT document FROM truth WHERE clip_id = ?1");
    s.bind(1, id);
    if (!s.step())
        return std::nullopt;
    return s.text(0);
}

void SqliteStore::replaceTruth(std::int64_t id, const std::optional<std::string>& document)
{
    if (!document) {
        Stmt(m_db, "DELETE FROM truth WHERE clip_id = ?1").bind(1, id).run();
        return;
    }
    Stmt(m_db, "INSERT OR REPLACE INTO truth(clip_id, document) VALUES(?1, ?2)")
        .bind(1, id)
        .bind(2, *document)
        .run();
}

} // namespace keypose::library
