// The queries of cache.db (disposable): analyses, pose descriptors, thumbnails.
#include "core/library/sqlite_store.h"

#include "core/kinematics/pose_descriptor.h"
#include "core/library/sqlite_detail.h"

namespace keypose::library {
using namespace sqlite_impl;

std::map<std::int64_t, CacheEntry> SqliteStore::cacheEntries() const
{
    Stmt s(m_db,
        "SELECT clip_id, input_key, frames, fps, joints, layout, automatic, problem "
        "FROM cache.results");
    std::map<std::int64_t, CacheEntry> out;
    while (s.step())
        out[s.i64(0)] = { s.i64(0), s.text(1), s.i32(2), s.f64(3), s.i32(4), s.text(5),
            s.blob<int>(6), s.text(7) };
    return out;
}

void SqliteStore::storeResult(
    const CacheEntry& e, const std::vector<std::uint8_t>& analysisBlob, const StoredDescriptors& d)
{
    Stmt(m_db,
        "INSERT OR REPLACE INTO cache.results(clip_id, input_key, frames, fps, joints, "
        "layout, automatic, problem, analysis) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")
        .bind(1, e.clipId)
        .bind(2, e.inputKey)
        .bind(3, e.frames)
        .bind(4, e.fps)
        .bind(5, e.joints)
        .bind(6, e.layout)
        .bindBlob(7, e.automatic.data(), e.automatic.size() * sizeof(int))
        .bind(8, e.problem)
        .bindBlob(9, analysisBlob.data(), analysisBlob.size())
        .run();
    Stmt(m_db, "DELETE FROM cache.descriptors WHERE clip_id = ?1").bind(1, e.clipId).run();
    if (!d.frames.empty())
        Stmt(m_db, "INSERT INTO cache.descriptors(clip_id, frames, vals) VALUES(?1, ?2, ?3)")
            .bind(1, e.clipId)
            .bindBlob(2, d.frames.data(), d.frames.size() * sizeof(int))
            .bindBlob(3, d.values.data(), d.values.size() * sizeof(float))
            .run();
    // Thumbnails of an older analysis may show frames that are no longer keyposes: drop them.
    Stmt(m_db, "DELETE FROM cache.thumbnails WHERE clip_id = ?1").bind(1, e.clipId).run();
}

std::optional<std::vector<std::uint8_t>> SqliteStore::analysisBlob(
    std::int64_t id, const std::string& inputKey) const
{
    Stmt s(m_db,
        "SELECT analysis FROM cache.results WHERE clip_id = ?1 AND input_key = ?2 "
        "AND problem = '' AND analysis IS NOT NULL");
    s.bind(1, id).bind(2, inputKey);
    if (!s.step())
        return std::nullopt;
    return s.blob<std::uint8_t>(0);
}

std::vector<StoredDescriptors> SqliteStore::descriptors() const
{
    Stmt s(m_db, "SELECT clip_id, frames, vals FROM cache.descriptors");
    std::vector<StoredDescriptors> out;
    while (s.step())
        out.push_back({ s.i64(0), s.blob<int>(1), s.blob<float>(2) });
    return out;
}

void SqliteStore::addDescriptors(const StoredDescriptors& d)
{
    std::map<int, const float*> merged;
    std::vector<int> oldFrames;
    std::vector<float> oldValues;
    {
        Stmt s(m_db, "SELECT frames, vals FROM cache.descriptors WHERE clip_id = ?1");
        s.bind(1, d.clipId);
        if (s.step()) {
            oldFrames = s.blob<int>(0);
            oldValues = s.blob<float>(1);
        }
    }
    if (oldValues.size() != oldFrames.size() * kDescriptorSize)
        oldFrames.clear();
    for (size_t i = 0; i < oldFrames.size(); ++i)
        merged[oldFrames[i]] = oldValues.data() + i * kDescriptorSize;
    for (size_t i = 0; i < d.frames.size(); ++i)
        merged[d.frames[i]] = d.values.data() + i * kDescriptorSize;
    std::vector<int> frames;
    std::vector<float> values;
    for (auto [f, v] : merged) {
        frames.push_back(f);
        values.insert(values.end(), v, v + kDescriptorSize);
    }
    Stmt(m_db, "INSERT OR REPLACE INTO cache.descriptors(clip_id, frames, vals) VALUES(?1, ?2, ?3)")
        .bind(1, d.clipId)
        .bindBlob(2, frames.data(), frames.size() * sizeof(int))
        .bindBlob(3, values.data(), values.size() * sizeof(float))
        .run();
}

void SqliteStore::dropCache(std::int64_t id)
{
    for (const char* sql : { "DELETE FROM cache.results WHERE clip_id = ?1",
             "DELETE FROM cache.descriptors WHERE clip_id = ?1",
             "DELETE FROM cache.thumbnails WHERE clip_id = ?1" })
        Stmt(m_db, sql).bind(1, id).run();
}

void SqliteStore::dropCacheExcept(const std::vector<std::int64_t>& keep)
{
    exec("CREATE TEMP TABLE IF NOT EXISTS keep_ids(id INTEGER PRIMARY KEY); DELETE FROM keep_ids;");
    Stmt ins(m_db, "INSERT OR IGNORE INTO keep_ids(id) VALUES(?1)");
    for (std::int64_t id : keep)
        ins.bind(1, id).run();
    exec("DELETE FROM cache.results WHERE clip_id NOT IN (SELECT id FROM keep_ids);"
         "DELETE FROM cache.descriptors WHERE clip_id NOT IN (SELECT id FROM keep_ids);"
         "DELETE FROM cache.thumbnails WHERE clip_id NOT IN (SELECT id FROM keep_ids);");
}

std::optional<std::vector<unsigned char>> SqliteStore::thumbnail(
    std::int64_t id, int frame, int size) const
{
    Stmt s(
        m_db, "SELECT png FROM cache.thumbnails WHERE clip_id = ?1 AND frame = ?2 AND size = ?3");
    s.bind(1, id).bind(2, frame).bind(3, size);
    if (!s.step())
        return std::nullopt;
    return s.blob<unsigned char>(0);
}

void SqliteStore::storeThumbnail(
    std::int64_t id, int frame, int size, const std::vector<unsigned char>& png)
{
    Stmt(m_db,
        "INSERT OR REPLACE INTO cache.thumbnails(clip_id, frame, size, png) "
        "VALUES(?1, ?2, ?3, ?4)")
        .bind(1, id)
        .bind(2, frame)
        .bind(3, size)
        .bindBlob(4, png.data(), png.size())
        .run();
}

// 0 when the pragma cannot be read.
std::int64_t SqliteStore::cacheDataVersion() const
{
    sqlite3_stmt* st = nullptr;
    std::int64_t version = 0;
    if (sqlite3_prepare_v2(m_db, "PRAGMA cache.data_version", -1, &st, nullptr) == SQLITE_OK
        && sqlite3_step(st) == SQLITE_ROW)
        version = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return version;
}

} // namespace keypose::library
