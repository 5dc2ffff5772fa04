// The SQLite wrapper on real files: open modes, a busy database, transactions that roll back, and
// failures that come back as Status with SQLite's message.
#include "fdm/sqlite/sqlite.h"

#include <gtest/gtest.h>

#include "../common/temp_dir.h"

namespace fdm::sql {
namespace {

using fdm::testing::TempDir;

constexpr int kCreate = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;

Connection MustOpen(const std::string& path, int flags = kCreate) {
  Result<Connection> c = Connection::Open(path, flags);
  EXPECT_TRUE(c) << c.error().message();
  return c ? std::move(*c) : Connection();
}

TEST(Sqlite, OpenModes) {
  TempDir dir;
  const std::string path = dir.File("t.sqlite");
  Result<Connection> missing = Connection::Open(path, SQLITE_OPEN_READWRITE);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code(), StatusCode::kNotFound);
  {
    Connection rw = MustOpen(path);
    ASSERT_TRUE(rw.Exec("CREATE TABLE t (x INTEGER NOT NULL CHECK (x > 0))").ok());
  }
  Connection ro = MustOpen(path, SQLITE_OPEN_READONLY);
  EXPECT_EQ(*ro.QueryInt("SELECT count(*) FROM t"), 0);
  Status write = ro.Exec("INSERT INTO t VALUES (1)");
  EXPECT_EQ(write.code(), StatusCode::kIoError);
  EXPECT_NE(write.message().find("readonly database"), std::string::npos) << write.message();
}

TEST(Sqlite, ABusyDatabaseIsUnavailableAfterTheTimeout) {
  TempDir dir;
  const std::string path = dir.File("t.sqlite");
  Connection a = MustOpen(path);
  Connection b = MustOpen(path);
  ASSERT_TRUE(a.Exec("CREATE TABLE t (x)").ok());
  sqlite3_busy_timeout(b.get(), 50);
  Result<Transaction> holder = Transaction::Begin(a, Transaction::Kind::kImmediate);
  ASSERT_TRUE(holder);
  Result<Transaction> waiter = Transaction::Begin(b, Transaction::Kind::kImmediate);
  ASSERT_FALSE(waiter);
  EXPECT_EQ(waiter.error().code(), StatusCode::kUnavailable);
  EXPECT_NE(waiter.error().message().find("busy"), std::string::npos);
  ASSERT_TRUE(holder->Commit().ok());
  EXPECT_TRUE(Transaction::Begin(b, Transaction::Kind::kImmediate));
}

TEST(Sqlite, ATransactionNotCommittedRollsBack) {
  TempDir dir;
  Connection db = MustOpen(dir.File("t.sqlite"));
  ASSERT_TRUE(db.Exec("CREATE TABLE t (x INTEGER NOT NULL CHECK (x > 0))").ok());
  {
    Result<Transaction> tx = Transaction::Begin(db, Transaction::Kind::kImmediate);
    ASSERT_TRUE(tx);
    ASSERT_TRUE(db.Exec("INSERT INTO t VALUES (1)").ok());
    // A failing statement, as a change that stops halfway.
    Status failed = db.Exec("INSERT INTO t VALUES (-1)");
    EXPECT_EQ(failed.code(), StatusCode::kDataError);
    EXPECT_TRUE(db.InTransaction());
  }
  EXPECT_FALSE(db.InTransaction());
  EXPECT_EQ(*db.QueryInt("SELECT count(*) FROM t"), 0);
}

TEST(Sqlite, AnInnerTransactionJoinsTheOuterOne) {
  TempDir dir;
  Connection db = MustOpen(dir.File("t.sqlite"));
  ASSERT_TRUE(db.Exec("CREATE TABLE t (x)").ok());
  {
    Result<Transaction> outer = Transaction::Begin(db, Transaction::Kind::kImmediate);
    ASSERT_TRUE(outer);
    {
      Result<Transaction> inner = Transaction::Begin(db, Transaction::Kind::kImmediate);
      ASSERT_TRUE(inner);
      ASSERT_TRUE(db.Exec("INSERT INTO t VALUES (1)").ok());
      ASSERT_TRUE(inner->Commit().ok());
    }
    EXPECT_TRUE(db.InTransaction()) << "the inner commit ended the outer transaction";
  }
  EXPECT_EQ(*db.QueryInt("SELECT count(*) FROM t"), 0) << "the outer one decides";
}

TEST(Sqlite, FailuresCarrySqlitesMessage) {
  TempDir dir;
  Connection db = MustOpen(dir.File("t.sqlite"));
  ASSERT_TRUE(db.Exec("CREATE TABLE t (x INTEGER NOT NULL CHECK (x > 0), name TEXT UNIQUE)").ok());

  Result<Statement> bad = db.Prepare("SELEKT 1");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("syntax error"), std::string::npos);

  Result<Statement> insert = db.Prepare("INSERT INTO t VALUES (?, ?)");
  ASSERT_TRUE(insert);
  insert->Bind(1, int64_t{1}).Bind(2, "a");
  ASSERT_TRUE(insert->Run().ok());
  insert->Bind(1, int64_t{2});  // bindings are kept: the name repeats
  Status unique = insert->Run();
  EXPECT_EQ(unique.code(), StatusCode::kDataError);
  EXPECT_NE(unique.message().find("UNIQUE constraint failed: t.name"), std::string::npos)
      << unique.message();
  insert->BindNull(1).Bind(2, "b");
  Status not_null = insert->Run();
  EXPECT_NE(not_null.message().find("NOT NULL constraint failed: t.x"), std::string::npos)
      << not_null.message();
  // The statement stays usable after a failed step.
  insert->Bind(1, int64_t{3}).Bind(2, "c");
  EXPECT_TRUE(insert->Run().ok());

  Result<int64_t> none = db.QueryInt("SELECT x FROM t WHERE x > 100");
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code(), StatusCode::kNotFound);
  Result<Statement> values = db.Prepare("SELECT x, name FROM t ORDER BY x");
  ASSERT_TRUE(values);
  ASSERT_TRUE(*values->Step());
  EXPECT_EQ(values->Int(0), 1);
  EXPECT_EQ(values->Text(1), "a");
  EXPECT_EQ(values->OptionalDouble(0), std::optional<double>(1.0));
}

TEST(Sqlite, StatusFromCodeMapsByMeaning) {
  EXPECT_EQ(StatusFromCode(SQLITE_BUSY, nullptr, "x").code(), StatusCode::kUnavailable);
  EXPECT_EQ(StatusFromCode(SQLITE_CONSTRAINT_CHECK, nullptr, "x").code(), StatusCode::kDataError);
  EXPECT_EQ(StatusFromCode(SQLITE_NOTADB, nullptr, "x").code(), StatusCode::kDataError);
  EXPECT_EQ(StatusFromCode(SQLITE_READONLY, nullptr, "x").code(), StatusCode::kIoError);
  EXPECT_EQ(StatusFromCode(SQLITE_DONE, nullptr, "x").code(), StatusCode::kOk);
  EXPECT_EQ(StatusFromCode(SQLITE_FULL, nullptr, "ctx").message().rfind("ctx: ", 0), 0u);
}

}  // namespace
}  // namespace fdm::sql
