// A small RAII layer over the SQLite C API, shared by the calibration database and the job store:
// a Connection owns one sqlite3 handle, a Statement one prepared statement, a Transaction rolls
// back unless committed. Failures come back as Status with SQLite's message and the caller's
// context. Its users keep it out of their public headers, so SQLite stays inside their sources.
//
// Thread-safety: none. A Connection and its Statements belong to one thread at a time.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm::sql {

// Maps an SQLite result code to a Status: busy and locked are Unavailable, constraint failures
// (the schema refused the data) and a damaged or foreign file DataError, refused I/O IoError.
Status StatusFromCode(int rc, sqlite3* db, std::string_view context);

class Statement {
 public:
  Statement() = default;
  Statement(sqlite3_stmt* stmt, sqlite3* db) : stmt_(stmt), db_(db) {}
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Binds parameter `index` (1-based). A wrong index is a bug and asserts.
  Statement& Bind(int index, double value);
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<int64_t>(value)); }
  Statement& Bind(int index, std::string_view value);
  Statement& Bind(int index, const char* value) { return Bind(index, std::string_view(value)); }
  Statement& Bind(int index, const std::string& value) {
    return Bind(index, std::string_view(value));
  }
  Statement& BindNull(int index);
  Statement& Bind(int index, const std::optional<double>& value);
  Statement& Bind(int index, const std::optional<int64_t>& value);

  // Advances: true when a row is ready, false when the statement is done.
  Result<bool> Step();
  // Steps to completion, for statements that return no rows.
  Status Run();
  // Makes the statement ready to run again; bindings are kept.
  void Reset();

  bool IsNull(int column) const;
  double Double(int column) const;
  int64_t Int(int column) const;
  std::string Text(int column) const;
  std::optional<double> OptionalDouble(int column) const;
  std::optional<int64_t> OptionalInt(int column) const;

 private:
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
};

class Connection {
 public:
  // Opens `path` with sqlite3_open_v2 `flags`. CantOpen becomes NotFound ("PATH: no such
  // database file") when the file is missing and creation was not asked for.
  static Result<Connection> Open(const std::string& path, int flags);

  Connection() = default;
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  // Runs one or more statements that return no rows.
  Status Exec(std::string_view sql);
  Result<Statement> Prepare(std::string_view sql);
  // Runs a query that returns one integer (a PRAGMA, a count). NotFound when it returns no row.
  Result<int64_t> QueryInt(std::string_view sql);
  // Runs a query that returns one text value.
  Result<std::string> QueryText(std::string_view sql);
  int64_t LastInsertRowId() const;
  bool InTransaction() const;
  sqlite3* get() const { return db_; }

 private:
  explicit Connection(sqlite3* db) : db_(db) {}
  sqlite3* db_ = nullptr;
};

// A transaction that rolls back when it goes out of scope uncommitted.
class Transaction {
 public:
  enum class Kind { kDeferred, kImmediate };
  // Begins a transaction. Writers use kImmediate: it takes the write lock up front (waiting up to
  // the busy timeout), so a reader that later wants to write cannot deadlock with another writer.
  // Inside an open transaction it joins that one: Commit does nothing and the outer one decides.
  // REQUIRES: no kImmediate inside a kDeferred one (the lock could not be taken up front).
  static Result<Transaction> Begin(Connection& db, Kind kind);

  Transaction(Transaction&& other) noexcept;
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  Status Commit();

 private:
  explicit Transaction(Connection* db) : db_(db) {}
  Connection* db_ = nullptr;  // null once committed, rolled back or moved from
};

}  // namespace fdm::sql
