// The library's SQLite schemas: library.db's history of versions (each migration kept as it
// shipped) and cache.db's one schema (docs/library.md).
#include "core/library/sqlite_detail.h"
#include "core/library/sqlite_store.h"

namespace keypose::library {
namespace sqlite_impl {

// Schema history. Version 1: identities and edits. Version 2 (migrateV1toV2): notes, parameters
// per library and per clip. Version 3 (migrateV2toV3): ground truth per clip.
const char* const kLibraryV1 = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE clips(
  id INTEGER PRIMARY KEY,
  rel_path TEXT NOT NULL UNIQUE,
  format TEXT NOT NULL,
  size INTEGER NOT NULL,
  mtime_ns INTEGER NOT NULL,
  content_hash TEXT NOT NULL,
  missing INTEGER NOT NULL DEFAULT 0);
CREATE INDEX clips_hash ON clips(content_hash);
CREATE TABLE edits(
  clip_id INTEGER NOT NULL REFERENCES clips(id) ON DELETE CASCADE,
  frame INTEGER NOT NULL,
  keypose INTEGER NOT NULL,
  PRIMARY KEY(clip_id, frame));
PRAGMA user_version = 1;
)sql";

const char* const kMigrateV1toV2 = R"sql(
ALTER TABLE clips ADD COLUMN note TEXT NOT NULL DEFAULT '';
CREATE TABLE library_params(name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE clip_params(
  clip_id INTEGER NOT NULL REFERENCES clips(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY(clip_id, name));
PRAGMA user_version = 2;
)sql";

// One row per clip that has ground truth: the `<clip>.truth.json` document itself (docs/formats.md,
// "Ground truth"), so the database and the file never disagree on what a field means.
const char* const kMigrateV2toV3 = R"sql(
CREATE TABLE truth(
  clip_id INTEGER PRIMARY KEY REFERENCES clips(id) ON DELETE CASCADE,
  document TEXT NOT NULL);
PRAGMA user_version = 3;
)sql";

// Version 4: each override's time of change (per-frame last writer wins, docs/library.md), a
// `generation` counter bumped by triggers on every user table (Library::userDataStamp: one
// indexed read tells a window that another connection or process changed user data), the
// application id and a `format` meta row that tell a Keypose library from any other SQLite file.
const char* const kMigrateV3toV4 = R"sql(
ALTER TABLE edits ADD COLUMN changed_at INTEGER NOT NULL DEFAULT 0;
CREATE TABLE generation(id INTEGER PRIMARY KEY CHECK(id = 1), value INTEGER NOT NULL);
INSERT INTO generation(id, value) VALUES(1, 0);
CREATE TRIGGER edits_insert AFTER INSERT ON edits BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER edits_update AFTER UPDATE ON edits BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER edits_delete AFTER DELETE ON edits BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER truth_insert AFTER INSERT ON truth BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER truth_update AFTER UPDATE ON truth BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER truth_delete AFTER DELETE ON truth BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clips_insert AFTER INSERT ON clips BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clips_update AFTER UPDATE ON clips BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clips_delete AFTER DELETE ON clips BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER library_params_insert AFTER INSERT ON library_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER library_params_update AFTER UPDATE ON library_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER library_params_delete AFTER DELETE ON library_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clip_params_insert AFTER INSERT ON clip_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clip_params_update AFTER UPDATE ON clip_params
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER clip_params_delete AFTER DELETE ON clip_params
  BEGIN UPDATE generation SET value = value + 1; END;
INSERT OR REPLACE INTO meta(key, value) VALUES('format', 'keypose-library');
PRAGMA application_id = 1263555397;
PRAGMA user_version = 4;
)sql";
static_assert(SqliteStore::kLibraryApplicationId == 1263555397);

// Version 5 (issue 17): curating. A rating and a colour label are columns of the clip, beside
// its note (each change one UPDATE of that column: a rating and a label set at once by two
// writers both land); tags are one row each, unique per clip without regard to ASCII case.
// The clips triggers already bump `generation` for the columns; `tags` gets its own. The values
// are checked by triggers rather than CHECK constraints: quick_check, run at every open,
// evaluates CHECKs on every row (2,500 clips: quick_check 0.5 → 2.1 ms), never triggers.
const char* const kMigrateV4toV5 = R"sql(
ALTER TABLE clips ADD COLUMN rating INTEGER NOT NULL DEFAULT 0;
ALTER TABLE clips ADD COLUMN label TEXT NOT NULL DEFAULT 'none';
CREATE TRIGGER clips_curation_insert BEFORE INSERT ON clips
  WHEN NEW.rating NOT BETWEEN 0 AND 5
    OR NEW.label NOT IN ('none', 'red', 'yellow', 'green', 'blue', 'purple')
  BEGIN SELECT RAISE(ABORT, 'a rating is 0 to 5; a label none, red, yellow, green, blue, purple');
  END;
CREATE TRIGGER clips_curation_update BEFORE UPDATE OF rating, label ON clips
  WHEN NEW.rating NOT BETWEEN 0 AND 5
    OR NEW.label NOT IN ('none', 'red', 'yellow', 'green', 'blue', 'purple')
  BEGIN SELECT RAISE(ABORT, 'a rating is 0 to 5; a label none, red, yellow, green, blue, purple');
  END;
CREATE TABLE tags(
  clip_id INTEGER NOT NULL REFERENCES clips(id) ON DELETE CASCADE,
  tag TEXT NOT NULL COLLATE NOCASE,
  PRIMARY KEY(clip_id, tag));
CREATE INDEX tags_tag ON tags(tag);
CREATE TRIGGER tags_insert AFTER INSERT ON tags
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER tags_update AFTER UPDATE ON tags
  BEGIN UPDATE generation SET value = value + 1; END;
CREATE TRIGGER tags_delete AFTER DELETE ON tags
  BEGIN UPDATE generation SET value = value + 1; END;
PRAGMA user_version = 5;
)sql";

// The cache has no migrations: another version is dropped and rebuilt.
const char* const kCacheDdl = R"sql(
CREATE TABLE cache.results(
  clip_id INTEGER PRIMARY KEY,
  input_key TEXT NOT NULL,
  frames INTEGER NOT NULL,
  fps REAL NOT NULL,
  joints INTEGER NOT NULL,
  layout TEXT NOT NULL,
  automatic BLOB,
  problem TEXT NOT NULL,
  analysis BLOB);
CREATE TABLE cache.descriptors(clip_id INTEGER PRIMARY KEY, frames BLOB NOT NULL,
  vals BLOB NOT NULL);
CREATE TABLE cache.thumbnails(clip_id INTEGER NOT NULL, frame INTEGER NOT NULL,
  size INTEGER NOT NULL, png BLOB NOT NULL, PRIMARY KEY(clip_id, frame, size));
PRAGMA cache.user_version = 1;
)sql";

} // namespace sqlite_impl

const char* SqliteStore::libraryDdlV1()
{
    return sqlite_impl::kLibraryV1;
}

const char* SqliteStore::libraryMigrationV1toV2()
{
    return sqlite_impl::kMigrateV1toV2;
}

const char* SqliteStore::libraryMigrationV2toV3()
{
    return sqlite_impl::kMigrateV2toV3;
}

const char* SqliteStore::libraryMigrationV3toV4()
{
    return sqlite_impl::kMigrateV3toV4;
}

} // namespace keypose::library
