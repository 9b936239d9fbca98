// Inside the SQLite store (sqlite_store.h): the statement wrapper, the error with SQLite's code,
// and the schema texts (sqlite_schema.cpp). Included by the sqlite_store*.cpp units only.
#pragma once

#include "core/library/library_error.h"

#include <cstdint>
#include <cstring>
#include <sqlite3.h>
#include <string>
#include <vector>

namespace keypose::library::sqlite_impl {

// Schema history and the cache's schema (sqlite_schema.cpp).
extern const char* const kLibraryV1;
extern const char* const kMigrateV1toV2;
extern const char* const kMigrateV2toV3;
extern const char* const kMigrateV3toV4;
extern const char* const kMigrateV4toV5;
extern const char* const kCacheDdl;

// An error of SQLite with its primary result code (SQLITE_BUSY, SQLITE_CORRUPT, …).
class SqliteError : public LibraryError {
public:
    SqliteError(const std::string& what, int code)
        : LibraryError(what)
        , code(code)
    {
    }
    int code;
};

[[noreturn]] inline void fail(sqlite3* db, const std::string& what)
{
    throw SqliteError(what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"),
        db ? sqlite3_extended_errcode(db) & 0xff : SQLITE_NOMEM);
}

// One prepared statement; columns and parameters 0-based / 1-based as in SQLite.
class Stmt {
public:
    Stmt(sqlite3* db, const char* sql)
        : m_db(db)
    {
        if (sqlite3_prepare_v2(db, sql, -1, &m_stmt, nullptr) != SQLITE_OK)
            fail(db, std::string("cannot prepare '") + sql + "'");
    }
    ~Stmt() { sqlite3_finalize(m_stmt); }
    Stmt& bind(int i, std::int64_t v)
    {
        sqlite3_bind_int64(m_stmt, i, v);
        return *this;
    }
    Stmt& bind(int i, int v)
    {
        sqlite3_bind_int(m_stmt, i, v);
        return *this;
    }
    Stmt& bind(int i, double v)
    {
        sqlite3_bind_double(m_stmt, i, v);
        return *this;
    }
    Stmt& bind(int i, const std::string& v)
    {
        sqlite3_bind_text(m_stmt, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
        return *this;
    }
    Stmt& bindBlob(int i, const void* data, size_t bytes)
    {
        sqlite3_bind_blob64(m_stmt, i, bytes ? data : "", bytes, SQLITE_TRANSIENT);
        return *this;
    }
    bool step() // true: a row is ready
    {
        const int rc = sqlite3_step(m_stmt);
        if (rc == SQLITE_ROW)
            return true;
        if (rc != SQLITE_DONE)
            fail(m_db, "database error");
        return false;
    }
    void run()
    {
        step();
        sqlite3_reset(m_stmt);
    }
    std::int64_t i64(int c) const { return sqlite3_column_int64(m_stmt, c); }
    int i32(int c) const { return sqlite3_column_int(m_stmt, c); }
    double f64(int c) const { return sqlite3_column_double(m_stmt, c); }
    std::string text(int c) const
    {
        const auto* p = sqlite3_column_text(m_stmt, c);
        return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(m_stmt, c))
                 : "";
    }
    template <class T> std::vector<T> blob(int c) const
    {
        const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(m_stmt, c));
        const int n = sqlite3_column_bytes(m_stmt, c);
        std::vector<T> out(n / sizeof(T));
        if (p && n)
            std::memcpy(out.data(), p, out.size() * sizeof(T));
        return out;
    }
    bool isNull(int c) const { return sqlite3_column_type(m_stmt, c) == SQLITE_NULL; }

private:
    sqlite3* m_db;
    sqlite3_stmt* m_stmt = nullptr;
};

} // namespace keypose::library::sqlite_impl
