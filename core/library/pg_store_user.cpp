// The queries of PgStore (pg_store.h) on the server: meta, clips, curating, edits (one row per
// override, with who and when), parameters, ground truth. Every statement is parameterised.
#include "core/library/pg_detail.h"
#include "core/library/pg_store.h"

#include <chrono>

namespace keypose::library {
namespace {
std::string str(std::int64_t v)
{
    return std::to_string(v);
}

constexpr const char* kClipColumns
    = "SELECT id, rel_path, format, size, mtime_ns, content_hash, missing, note, rating, label "
      "FROM clips";

StoredClip readClip(const PgStore::Result& r, int i)
{
    return { r.i64(i, 0), r.text(i, 1), r.text(i, 2), r.i64(i, 3), r.i64(i, 4), r.text(i, 5),
        r.boolean(i, 6), r.text(i, 7), r.i32(i, 8), r.text(i, 9) };
}
} // namespace

std::string PgStore::meta(const std::string& key) const
{
    Result r = run("SELECT value FROM meta WHERE key = $1", { key });
    return r.rows() ? r.text(0, 0) : "";
}

void PgStore::setMeta(const std::string& key, const std::string& value)
{
    write("INSERT INTO meta(key, value) VALUES($1, $2) "
          "ON CONFLICT(key) DO UPDATE SET value = excluded.value",
        { key, value });
}

std::vector<StoredClip> PgStore::clips() const
{
    // COLLATE "C": the byte order SQLite's ORDER BY rel_path gives.
    Result r = run((std::string(kClipColumns) + " ORDER BY rel_path COLLATE \"C\"").c_str());
    std::vector<StoredClip> out;
    out.reserve(r.rows());
    for (int i = 0; i < r.rows(); ++i)
        out.push_back(readClip(r, i));
    return out;
}

std::optional<StoredClip> PgStore::clip(std::int64_t id) const
{
    Result r = run((std::string(kClipColumns) + " WHERE id = $1").c_str(), { str(id) });
    if (!r.rows())
        return std::nullopt;
    return readClip(r, 0);
}

std::int64_t PgStore::insertClip(const StoredClip& c)
{
    Result r = write("INSERT INTO clips(rel_path, format, size, mtime_ns, content_hash, missing, "
                     "note) VALUES($1, $2, $3, $4, $5, $6, $7) RETURNING id",
        { c.relPath, c.format, str(c.size), str(c.mtimeNs), c.contentHash,
            c.missing ? "true" : "false", c.note });
    return r.i64(0, 0);
}

void PgStore::updateClip(const StoredClip& c)
{
    write("UPDATE clips SET rel_path = $2, format = $3, size = $4, mtime_ns = $5, "
          "content_hash = $6, missing = $7 WHERE id = $1",
        { str(c.id), c.relPath, c.format, str(c.size), str(c.mtimeNs), c.contentHash,
            c.missing ? "true" : "false" });
}

void PgStore::setMissing(std::int64_t id, bool missing)
{
    write("UPDATE clips SET missing = $2 WHERE id = $1", { str(id), missing ? "true" : "false" });
}

void PgStore::setNote(std::int64_t id, const std::string& note)
{
    write("UPDATE clips SET note = $2 WHERE id = $1", { str(id), note });
}

void PgStore::setRating(std::int64_t id, int rating)
{
    write("UPDATE clips SET rating = $2 WHERE id = $1", { str(id), str(rating) });
}

void PgStore::setLabel(std::int64_t id, const std::string& label)
{
    write("UPDATE clips SET label = $2 WHERE id = $1", { str(id), label });
}

bool PgStore::addTag(std::int64_t id, const std::string& tag)
{
    // Unique per clip without regard to case (the unique index on lower(tag)), as NOCASE.
    return write("INSERT INTO tags(clip_id, tag) VALUES($1, $2) "
                 "ON CONFLICT(clip_id, lower(tag)) DO NOTHING",
               { str(id), tag })
               .changed()
        > 0;
}

bool PgStore::removeTag(std::int64_t id, const std::string& tag)
{
    return write("DELETE FROM tags WHERE clip_id = $1 AND lower(tag) = lower($2)",
               { str(id), tag })
               .changed()
        > 0;
}

std::vector<std::string> PgStore::tags(std::int64_t id) const
{
    Result r = run("SELECT tag FROM tags WHERE clip_id = $1 ORDER BY lower(tag) COLLATE \"C\"",
        { str(id) });
    std::vector<std::string> out;
    for (int i = 0; i < r.rows(); ++i)
        out.push_back(r.text(i, 0));
    return out;
}

std::map<std::int64_t, std::vector<std::string>> PgStore::allTags() const
{
    Result r = run("SELECT clip_id, tag FROM tags ORDER BY clip_id, lower(tag) COLLATE \"C\"");
    std::map<std::int64_t, std::vector<std::string>> out;
    for (int i = 0; i < r.rows(); ++i)
        out[r.i64(i, 0)].push_back(r.text(i, 1));
    return out;
}

std::vector<std::int64_t> PgStore::clipsWithTruth() const
{
    Result r = run("SELECT clip_id FROM truth ORDER BY clip_id");
    std::vector<std::int64_t> out;
    for (int i = 0; i < r.rows(); ++i)
        out.push_back(r.i64(i, 0));
    return out;
}

bool PgStore::hasTruth(std::int64_t id) const
{
    return run("SELECT 1 FROM truth WHERE clip_id = $1", { str(id) }).rows() > 0;
}

void PgStore::deleteClip(std::int64_t id)
{
    write("DELETE FROM clips WHERE id = $1", { str(id) });
    dropCache(id);
}

KeyposeEdits PgStore::edits(std::int64_t id) const
{
    Result r = run("SELECT frame, keypose FROM edits WHERE clip_id = $1", { str(id) });
    KeyposeEdits e;
    for (int i = 0; i < r.rows(); ++i)
        e.overrides[r.i32(i, 0)] = r.boolean(i, 1);
    return e;
}

std::map<std::int64_t, KeyposeEdits> PgStore::allEdits() const
{
    Result r = run("SELECT clip_id, frame, keypose FROM edits");
    std::map<std::int64_t, KeyposeEdits> out;
    for (int i = 0; i < r.rows(); ++i)
        out[r.i64(i, 0)].overrides[r.i32(i, 1)] = r.boolean(i, 2);
    return out;
}

void PgStore::replaceEdits(std::int64_t id, const KeyposeEdits& edits)
{
    const std::int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::system_clock::now().time_since_epoch())
                                 .count();
    write("DELETE FROM edits WHERE clip_id = $1", { str(id) });
    for (const auto& [frame, on] : edits.overrides)
        write("INSERT INTO edits(clip_id, frame, keypose, changed_at) VALUES($1, $2, $3, $4)",
            { str(id), str(frame), on ? "true" : "false", str(now) });
}

void PgStore::setOverride(
    std::int64_t id, int frame, std::optional<bool> keypose, std::int64_t changedAtMs)
{
    if (!keypose) {
        write("DELETE FROM edits WHERE clip_id = $1 AND frame = $2", { str(id), str(frame) });
        return;
    }
    // Last writer wins per frame; who wrote it is the writer's PostgreSQL role.
    write("INSERT INTO edits(clip_id, frame, keypose, changed_at) VALUES($1, $2, $3, $4) "
          "ON CONFLICT(clip_id, frame) DO UPDATE SET keypose = excluded.keypose, "
          "changed_at = excluded.changed_at, changed_by = current_user",
        { str(id), str(frame), *keypose ? "true" : "false", str(changedAtMs) });
}

void PgStore::clearEdits(std::int64_t id)
{
    write("DELETE FROM edits WHERE clip_id = $1", { str(id) });
}

std::int64_t PgStore::generation() const
{
    Result r = run("SELECT value FROM generation WHERE id = 1");
    return r.rows() ? r.i64(0, 0) : 0;
}

NameValues PgStore::libraryParams() const
{
    Result r = run("SELECT name, value FROM library_params ORDER BY name COLLATE \"C\"");
    NameValues out;
    for (int i = 0; i < r.rows(); ++i)
        out.emplace_back(r.text(i, 0), r.text(i, 1));
    return out;
}

void PgStore::setLibraryParams(const NameValues& values)
{
    write("DELETE FROM library_params");
    for (const auto& [n, v] : values)
        setLibraryParam(n, v);
}

void PgStore::setLibraryParam(const std::string& name, const std::string& value)
{
    write("INSERT INTO library_params(name, value) VALUES($1, $2) "
          "ON CONFLICT(name) DO UPDATE SET value = excluded.value",
        { name, value });
}

NameValues PgStore::clipOverrides(std::int64_t id) const
{
    Result r = run("SELECT name, value FROM clip_params WHERE clip_id = $1 "
                   "ORDER BY name COLLATE \"C\"",
        { str(id) });
    NameValues out;
    for (int i = 0; i < r.rows(); ++i)
        out.emplace_back(r.text(i, 0), r.text(i, 1));
    return out;
}

void PgStore::setClipParam(
    std::int64_t id, const std::string& name, const std::optional<std::string>& value)
{
    if (!value) {
        write("DELETE FROM clip_params WHERE clip_id = $1 AND name = $2", { str(id), name });
        return;
    }
    write("INSERT INTO clip_params(clip_id, name, value) VALUES($1, $2, $3) "
          "ON CONFLICT(clip_id, name) DO UPDATE SET value = excluded.value",
        { str(id), name, *value });
}

void PgStore::setClipOverrides(std::int64_t id, const NameValues& values)
{
    write("DELETE FROM clip_params WHERE clip_id = $1", { str(id) });
    for (const auto& [n, v] : values)
        setClipParam(id, n, v);
}

std::optional<std::string> PgStore::truthDocument(std::int64_t id) const
{
    Result r = run("SELECT document FROM truth WHERE clip_id = $1", { str(id) });
    if (!r.rows())
        return std::nullopt;
    return r.text(0, 0);
}

void PgStore::replaceTruth(std::int64_t id, const std::optional<std::string>& document)
{
    if (!document) {
        write("DELETE FROM truth WHERE clip_id = $1", { str(id) });
        return;
    }
    write("INSERT INTO truth(clip_id, document) VALUES($1, $2) ON CONFLICT(clip_id) DO UPDATE "
          "SET document = excluded.document, changed_at = now(), changed_by = current_user",
        { str(id), *document });
}

} // namespace keypose::library
