#pragma once
// Thin RAII layer over the sqlite3 C API: a connection, prepared statements, and an IMMEDIATE transaction.
// Errors throw StoreError naming the SQL that failed.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace gmdem::server::sql {

struct StoreError : std::runtime_error {
    explicit StoreError(const std::string& what, int sqlite_code = 0, int system_errno = 0)
        : std::runtime_error(what), sqlite_code(sqlite_code), system_errno(system_errno) {}
    int sqlite_code;   // extended result code; 0 when the error is not SQLite's
    int system_errno;  // errno of the failed system call, where SQLite had one
    // The disk (or quota) is full: SQLITE_FULL, or an I/O error whose system call failed with ENOSPC/EDQUOT.
    bool storage_full() const;
};

class Connection {
  public:
    explicit Connection(const std::filesystem::path& file);  // WAL, busy_timeout, foreign keys
    ~Connection();
    Connection(const Connection&) = delete;
    Connection& operator=(const Connection&) = delete;

    void exec(std::string_view sql);  // one or more statements, no results
    sqlite3* handle() const { return db_; }
    std::int64_t changes() const;

  private:
    sqlite3* db_ = nullptr;
};

class Statement {
  public:
    Statement(Connection& db, std::string_view sql);
    ~Statement();
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;

    Statement& bind(int index, std::string_view text);  // 1-based
    Statement& bind(int index, std::int64_t value);
    Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
    Statement& bind(int index, double value);
    Statement& bind_null(int index);
    Statement& bind_optional(int index, const std::optional<std::string>& text);

    bool step();  // true: a row is ready; false: done
    void run();   // step to completion, no rows expected

    std::string text(int col) const;  // NULL reads as ""
    std::int64_t integer(int col) const;
    double real(int col) const;
    bool is_null(int col) const;

  private:
    Connection& db_;
    sqlite3_stmt* stmt_ = nullptr;
    std::string sql_;
};

// BEGIN IMMEDIATE on construction; ROLLBACK on destruction unless commit() ran.
class ImmediateTransaction {
  public:
    explicit ImmediateTransaction(Connection& db);
    ~ImmediateTransaction();
    ImmediateTransaction(const ImmediateTransaction&) = delete;
    ImmediateTransaction& operator=(const ImmediateTransaction&) = delete;
    void commit();

  private:
    Connection& db_;
    bool done_ = false;
};

}  // namespace gmdem::server::sql
