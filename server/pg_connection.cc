#include "server/pg_connection.h"

#include <arpa/inet.h>

#include <cstring>

namespace ulysse::server {
namespace {

std::string Trimmed(const char* message) {
  std::string s = message ? message : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& c : s) {
    if (c == '\n' || c == '\t') c = ' ';
  }
  return s.empty() ? "unknown error" : s;
}

// SQLSTATE classes that mean "the server cannot work now", not "this
// statement is wrong": connection exception (08), operator intervention (57:
// shutting down, starting up), insufficient resources (53).
bool ServerUnavailable(const char* sqlstate) {
  if (!sqlstate) return false;
  return std::strncmp(sqlstate, "08", 2) == 0 || std::strncmp(sqlstate, "57", 2) == 0 ||
         std::strncmp(sqlstate, "53", 2) == 0;
}

}  // namespace

PgTarget ParsePgUri(const std::string& uri) {
  if (uri.rfind("postgresql://", 0) != 0 && uri.rfind("postgres://", 0) != 0) {
    // Shown without what stands before an '@' (it may hold a password).
    const size_t at = uri.find('@');
    const std::string shown = at == std::string::npos ? uri : "...@" + uri.substr(at + 1);
    throw Error("--store: '" + shown + "' is not a PostgreSQL URI: it must start with postgresql:// "
                "(e.g. postgresql://ulysse@db.example:5432/ulysse); leave it empty for SQLite in --data-dir");
  }
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(uri.c_str(), &error);
  if (!options) {
    const std::string why = Trimmed(error);
    PQfreemem(error);
    throw Error("--store: cannot parse the PostgreSQL URI: " + why);
  }
  std::string user, host, port, db;
  for (PQconninfoOption* o = options; o->keyword; ++o) {
    const std::string key = o->keyword;
    const std::string value = o->val ? o->val : "";
    if (key == "user") user = value;
    if (key == "host") host = value;
    if (key == "port") port = value;
    if (key == "dbname") db = value;
  }
  PQconninfoFree(options);
  if (!port.empty() && (port.find_first_not_of("0123456789,") != std::string::npos)) {
    throw Error("--store: the port of the PostgreSQL URI must be a number, got '" + port + "'");
  }
  PgTarget target;
  target.uri = uri;
  target.display = "postgresql://" + (user.empty() ? "" : user + "@") + (host.empty() ? "localhost" : host) +
                   (port.empty() ? "" : ":" + port) + "/" + db;
  return target;
}

PgResult& PgResult::operator=(PgResult&& other) noexcept {
  if (this != &other) {
    if (result_) PQclear(result_);
    result_ = other.result_;
    other.result_ = nullptr;
  }
  return *this;
}

PgResult::~PgResult() {
  if (result_) PQclear(result_);
}

std::string PgResult::Bytes(int row, int col) const {
  return std::string(PQgetvalue(result_, row, col), PQgetlength(result_, row, col));
}

int64_t PgResult::Int(int row, int col) const {
  if (PQgetlength(result_, row, col) != 8) throw Error("postgresql: expected an int8 column");
  uint32_t high = 0, low = 0;
  std::memcpy(&high, PQgetvalue(result_, row, col), 4);
  std::memcpy(&low, PQgetvalue(result_, row, col) + 4, 4);
  return static_cast<int64_t>((static_cast<uint64_t>(ntohl(high)) << 32) | ntohl(low));
}

bool PgResult::Bool(int row, int col) const { return PQgetlength(result_, row, col) == 1 && *PQgetvalue(result_, row, col) != 0; }

PgConnection::PgConnection(PgTarget target, std::function<void(bool, const std::string&)> on_reachable)
    : target_(std::move(target)), on_reachable_(std::move(on_reachable)) {}

PgConnection::~PgConnection() { Close(); }

void PgConnection::Close() {
  if (conn_) PQfinish(conn_);
  conn_ = nullptr;
  prepared_.clear();
}

void PgConnection::Lost(const std::string& why) {
  Close();
  last_failure_ = target_.display + ": " + why;
  retry_after_ = std::chrono::steady_clock::now() + kRetryInterval;
  if (on_reachable_) on_reachable_(false, last_failure_);
  throw StoreUnavailable("the store " + last_failure_);
}

void PgConnection::Reached() {
  if (on_reachable_) on_reachable_(true, "");
}

PGconn* PgConnection::Connected() {
  if (conn_ && PQstatus(conn_) == CONNECTION_OK) return conn_;
  Close();
  if (std::chrono::steady_clock::now() < retry_after_) throw StoreUnavailable("the store " + last_failure_);
  // Ours first, so that the URI's own settings override them: a bounded
  // connect, keepalives that notice a dead peer, statements that cannot hang
  // forever, and a name in pg_stat_activity.
  const char* keywords[] = {"connect_timeout", "keepalives_idle", "keepalives_interval", "keepalives_count",
                            "options", "application_name", "dbname", nullptr};
  const char* values[] = {"2", "10", "2", "3", "-c statement_timeout=10000 -c client_min_messages=warning", "ulysse-server", target_.uri.c_str(),
                          nullptr};
  conn_ = PQconnectdbParams(keywords, values, /*expand_dbname=*/1);
  if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
    Lost("cannot connect: " + Trimmed(conn_ ? PQerrorMessage(conn_) : "out of memory"));
  }
  return conn_;
}

void PgConnection::Check(PGconn* conn, const PGresult* result, const char* what) {
  const ExecStatusType status = result ? PQresultStatus(result) : PGRES_FATAL_ERROR;
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK || status == PGRES_PIPELINE_SYNC) return;
  const char* sqlstate = result ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  const std::string message = Trimmed(result ? PQresultErrorMessage(result) : PQerrorMessage(conn));
  if (PQstatus(conn) != CONNECTION_OK || ServerUnavailable(sqlstate)) Lost(message);
  throw Error(std::string("postgresql: ") + what + ": " + message);
}

void PgConnection::Prepare(PGconn* conn, const PgStatement& statement, int params) {
  if (prepared_.count(statement.name)) return;
  PGresult* raw = PQprepare(conn, statement.name, statement.sql, params, nullptr);
  PgResult result(raw);
  Check(conn, raw, statement.name);
  prepared_.insert(statement.name);
}

namespace {
// libpq's parallel arrays for a statement's parameters.
struct ParamArrays {
  explicit ParamArrays(const std::vector<PgParam>& params) {
    for (const PgParam& p : params) {
      values.push_back(p.null ? nullptr : p.value.data());
      lengths.push_back(static_cast<int>(p.value.size()));
      formats.push_back(p.binary ? 1 : 0);
    }
  }
  int count() const { return static_cast<int>(values.size()); }
  std::vector<const char*> values;
  std::vector<int> lengths, formats;
};
}  // namespace

PgResult PgConnection::Exec(const PgStatement& statement, const std::vector<PgParam>& params) {
  PGconn* conn = Connected();
  Prepare(conn, statement, static_cast<int>(params.size()));
  const ParamArrays a(params);
  PGresult* raw = PQexecPrepared(conn, statement.name, a.count(), a.values.data(), a.lengths.data(),
                                 a.formats.data(), /*resultFormat=*/1);
  PgResult result(raw);
  Check(conn, raw, statement.name);
  Reached();
  return result;
}

void PgConnection::ExecScript(const std::string& what, const std::string& sql) {
  PGconn* conn = Connected();
  PGresult* raw = PQexec(conn, sql.c_str());
  PgResult result(raw);
  Check(conn, raw, what.c_str());
  Reached();
}

std::vector<PgResult> PgConnection::Transaction(
    const std::vector<std::pair<PgStatement, std::vector<PgParam>>>& batch) {
  PGconn* conn = Connected();
  for (const auto& [statement, params] : batch) Prepare(conn, statement, static_cast<int>(params.size()));
  if (!PQenterPipelineMode(conn)) Lost("cannot enter pipeline mode: " + Trimmed(PQerrorMessage(conn)));
  auto send_plain = [&](const char* sql) {
    return PQsendQueryParams(conn, sql, 0, nullptr, nullptr, nullptr, nullptr, 1) == 1;
  };
  bool sent = send_plain("BEGIN");
  for (const auto& [statement, params] : batch) {
    if (!sent) break;
    const ParamArrays a(params);
    sent = PQsendQueryPrepared(conn, statement.name, a.count(), a.values.data(), a.lengths.data(), a.formats.data(),
                               /*resultFormat=*/1) == 1;
  }
  sent = sent && send_plain("COMMIT") && PQpipelineSync(conn) == 1;
  if (!sent) Lost("sending a transaction failed: " + Trimmed(PQerrorMessage(conn)));

  // One result (then a null) per query sent, then the sync point. The first
  // failure is kept; the ones after it are the pipeline's aborted rest.
  std::vector<PgResult> results;
  std::string failure;
  const char* failed_sqlstate = nullptr;
  std::string failed_state;
  const size_t queries = batch.size() + 2;
  for (size_t i = 0; i < queries; ++i) {
    PGresult* raw = PQgetResult(conn);
    if (!raw) Lost("the connection closed in a transaction: " + Trimmed(PQerrorMessage(conn)));
    PgResult result(raw);
    const ExecStatusType status = PQresultStatus(raw);
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK && failure.empty()) {
      failure = Trimmed(PQresultErrorMessage(raw));
      if (const char* s = PQresultErrorField(raw, PG_DIAG_SQLSTATE)) failed_state = s;
      failed_sqlstate = failed_state.empty() ? nullptr : failed_state.c_str();
      if (status == PGRES_FATAL_ERROR && PQstatus(conn) != CONNECTION_OK) Lost(failure);
    }
    while (PGresult* extra = PQgetResult(conn)) PQclear(extra);  // the null that ends this query's results
    if (i > 0 && i + 1 < queries) results.push_back(std::move(result));
  }
  PGresult* sync = PQgetResult(conn);
  PgResult sync_result(sync);
  if (!sync || PQresultStatus(sync) != PGRES_PIPELINE_SYNC) {
    Lost("the transaction's sync point is missing: " + Trimmed(PQerrorMessage(conn)));
  }
  if (!PQexitPipelineMode(conn)) Lost("cannot leave pipeline mode: " + Trimmed(PQerrorMessage(conn)));
  if (!failure.empty()) {
    if (PQstatus(conn) != CONNECTION_OK || ServerUnavailable(failed_sqlstate)) Lost(failure);
    throw Error("postgresql: transaction: " + failure);
  }
  Reached();
  return results;
}

}  // namespace ulysse::server
