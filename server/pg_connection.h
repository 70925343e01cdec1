#pragma once
// One libpq connection to PostgreSQL that reconnects by itself. Statements
// are prepared once per connection, parameters and results travel in binary
// where they are bytes. A lost connection (or a server shutting down) throws
// StoreUnavailable and is reopened at the next use, at most every
// kRetryInterval; any other failure throws ulysse::Error naming the statement.
#include <libpq-fe.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "server/storage.h"

namespace ulysse::server {

// "postgresql://USER@HOST:PORT/DB" split into libpq's keywords, checked, and
// shown without the password.
struct PgTarget {
  std::string uri;      // as given
  std::string display;  // user@host:port/db, for messages and logs
};
// Throws ulysse::Error "--store: ..." saying what is wrong with the URI.
PgTarget ParsePgUri(const std::string& uri);

class PgResult {
 public:
  explicit PgResult(PGresult* result = nullptr) : result_(result) {}
  PgResult(PgResult&& other) noexcept : result_(other.result_) { other.result_ = nullptr; }
  PgResult& operator=(PgResult&& other) noexcept;
  ~PgResult();
  PgResult(const PgResult&) = delete;
  PgResult& operator=(const PgResult&) = delete;

  int Rows() const { return result_ ? PQntuples(result_) : 0; }
  bool Null(int row, int col) const { return PQgetisnull(result_, row, col) != 0; }
  // The raw value: bytea and text columns.
  std::string Bytes(int row, int col) const;
  // An int8 column (binary, big-endian); other integer widths are cast to int8 in SQL.
  int64_t Int(int row, int col) const;
  bool Bool(int row, int col) const;

 private:
  PGresult* result_ = nullptr;
};

// A statement's parameter: text, or bytes sent in binary (bytea).
struct PgParam {
  static PgParam Text(std::string v) { return {std::move(v), false, false}; }
  static PgParam Blob(std::string v) { return {std::move(v), true, false}; }
  static PgParam Int(int64_t v) { return {std::to_string(v), false, false}; }
  static PgParam Null() { return {"", false, true}; }
  std::string value;
  bool binary = false;
  bool null = false;
};

// A prepared statement: a name unique within the program and its SQL.
struct PgStatement {
  const char* name;
  const char* sql;
};

class PgConnection {
 public:
  static constexpr std::chrono::milliseconds kRetryInterval{250};

  // `on_reachable` is told true after every successful round trip, false
  // when the connection is lost.
  PgConnection(PgTarget target, std::function<void(bool reachable, const std::string& why)> on_reachable);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // Runs `statement` with `params`; results in binary.
  PgResult Exec(const PgStatement& statement, const std::vector<PgParam>& params = {});
  // A script of plain SQL (schema migrations), no parameters, no results.
  void ExecScript(const std::string& what, const std::string& sql);
  // Runs every statement of `batch` in one transaction and one round trip
  // (libpq pipeline mode): BEGIN, the statements, COMMIT. Returns each
  // statement's result, in order, once the COMMIT succeeded.
  std::vector<PgResult> Transaction(const std::vector<std::pair<PgStatement, std::vector<PgParam>>>& batch);
  void Close();

 private:
  PGconn* Connected();
  void Prepare(PGconn* conn, const PgStatement& statement, int params);
  // Throws for a failed result: StoreUnavailable when the connection is gone
  // or the server refuses work (shutting down, starting, out of resources).
  void Check(PGconn* conn, const PGresult* result, const char* what);
  [[noreturn]] void Lost(const std::string& why);
  void Reached();

  PgTarget target_;
  std::function<void(bool, const std::string&)> on_reachable_;
  PGconn* conn_ = nullptr;
  std::set<std::string> prepared_;
  std::chrono::steady_clock::time_point retry_after_{};
  std::string last_failure_;
};

}  // namespace ulysse::server
