// Internal to pg_store*.cpp: one PGresult owned, read by row and column.
#pragma once

#include "core/library/pg_store.h"

#include <libpq-fe.h>

#include <cstdlib>
#include <string>

namespace keypose::library {

class PgStore::Result {
public:
    explicit Result(PGresult* r)
        : m_r(r)
    {
    }
    ~Result() { PQclear(m_r); }
    Result(Result&& o) noexcept
        : m_r(o.m_r)
    {
        o.m_r = nullptr;
    }
    Result(const Result&) = delete;
    Result& operator=(const Result&) = delete;
    int rows() const { return PQntuples(m_r); }
    std::string text(int row, int col) const { return PQgetvalue(m_r, row, col); }
    bool null(int row, int col) const { return PQgetisnull(m_r, row, col) != 0; }
    std::int64_t i64(int row, int col) const { return std::strtoll(PQgetvalue(m_r, row, col), nullptr, 10); }
    int i32(int row, int col) const { return static_cast<int>(i64(row, col)); }
    bool boolean(int row, int col) const { return PQgetvalue(m_r, row, col)[0] == 't'; }
    std::string command() const { return PQcmdStatus(m_r); } // "COMMIT", "ROLLBACK", …
    // Rows changed by an INSERT / UPDATE / DELETE.
    int changed() const { return std::atoi(PQcmdTuples(m_r)); }

private:
    PGresult* m_r;
};

} // namespace keypose::library
