#include "server/sqlite_storage.h"

#include <condition_variable>
#include <utility>

#include "core/base/error.h"

namespace ulysse::server {
namespace {

// A prepared statement, finalized on scope exit. Failures throw with the
// statement and SQLite's message: they are bugs or a broken disk, not input.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw Error(std::string("sqlite prepare '") + sql + "': " + sqlite3_errmsg(db));
    }
  }
  // A statement prepared once and kept (the committer's, per frame): borrowed,
  // reset and cleared instead of finalized.
  Stmt(sqlite3* db, sqlite3_stmt* prepared) : db_(db), stmt_(prepared), owned_(false) {}
  ~Stmt() {
    if (owned_) {
      sqlite3_finalize(stmt_);
    } else {
      Reset();
    }
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& Bind(int i, const std::string& text) {
    Check(sqlite3_bind_text(stmt_, i, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& BindBlob(int i, const std::string& bytes) {
    Check(sqlite3_bind_blob(stmt_, i, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& Bind(int i, int64_t v) {
    Check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  // true: a row is available; false: done.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(std::string("sqlite step: ") + sqlite3_errmsg(db_));
  }
  // Step expecting a constraint violation as a normal outcome.
  bool StepInsert() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_DONE) return true;
    if ((rc & 0xff) == SQLITE_CONSTRAINT) return false;
    throw Error(std::string("sqlite insert: ") + sqlite3_errmsg(db_));
  }
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  std::string Text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_blob(stmt_, col));
    return p ? std::string(p, sqlite3_column_bytes(stmt_, col)) : std::string();
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) throw Error(std::string("sqlite bind: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  bool owned_ = true;
};

sqlite3_stmt* PreparePersistent(sqlite3* db, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt, nullptr) != SQLITE_OK) {
    throw Error(std::string("sqlite prepare '") + sql + "': " + sqlite3_errmsg(db));
  }
  return stmt;
}

void Exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    std::string m = message ? message : "?";
    sqlite3_free(message);
    throw Error(std::string("sqlite '") + sql + "': " + m);
  }
}

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS models (
  model_id TEXT PRIMARY KEY,
  name TEXT NOT NULL,
  format TEXT NOT NULL,
  files BLOB NOT NULL,
  summary BLOB NOT NULL,
  size_bytes INTEGER NOT NULL,
  created_unix_s REAL NOT NULL DEFAULT ((julianday('now') - 2440587.5) * 86400.0)
);
CREATE TABLE IF NOT EXISTS sessions (
  session_id TEXT PRIMARY KEY,
  model_id TEXT NOT NULL REFERENCES models(model_id),
  last_sequence INTEGER NOT NULL,
  record BLOB NOT NULL
);
CREATE TABLE IF NOT EXISTS results (
  session_id TEXT NOT NULL,
  sequence INTEGER NOT NULL,
  result BLOB NOT NULL,
  PRIMARY KEY (session_id, sequence)
) WITHOUT ROWID;
)sql";

}  // namespace

SqliteStorage::SqliteStorage(const std::filesystem::path& file, const SqliteOptions& options)
    : options_(options), file_(file) {
  if (sqlite3_open_v2(file.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    std::string m = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw Error(file.string() + ": cannot open the database: " + m);
  }
  try {
    sqlite3_busy_timeout(db_, 5000);
    Exec(db_, "PRAGMA journal_mode=WAL");
    Exec(db_, options_.synchronous_full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
    Exec(db_, "PRAGMA foreign_keys=ON");
    // Every session's row and recent results stay in memory: with SQLite's
    // default 2 MiB cache each commit re-read its pages from the file.
    Exec(db_, ("PRAGMA cache_size=" + std::to_string(-int64_t{options_.cache_mib} * 1024)).c_str());
    Exec(db_, kSchema);
    put_result_ = PreparePersistent(db_, "INSERT OR REPLACE INTO results(session_id, sequence, result) VALUES(?,?,?)");
    put_session_ = PreparePersistent(db_, "UPDATE sessions SET last_sequence=?, record=? WHERE session_id=?");
    trim_results_ = PreparePersistent(db_, "DELETE FROM results WHERE session_id=? AND sequence <= ("
                                           "SELECT sequence FROM results WHERE session_id=? ORDER BY sequence DESC "
                                           "LIMIT 1 OFFSET ?)");
  } catch (const Error& e) {
    FinalizeStatements();
    sqlite3_close(db_);
    throw Error(file.string() + ": " + e.what());
  }
  committer_ = std::make_unique<GroupCommitter>(
      options_.max_group, [this](const std::vector<const FrameCommit*>& group) { return WriteGroup(group); });
}

SqliteStorage::~SqliteStorage() {
  committer_->Stop();  // writes what is queued
  FinalizeStatements();
  sqlite3_close(db_);
}

void SqliteStorage::FinalizeStatements() {
  for (sqlite3_stmt** s : {&put_result_, &put_session_, &trim_results_}) {
    sqlite3_finalize(*s);
    *s = nullptr;
  }
}

bool SqliteStorage::PutModel(const ModelRecord& m) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "INSERT INTO models(model_id, name, format, files, summary, size_bytes) VALUES(?,?,?,?,?,?)");
  s.Bind(1, m.model_id).Bind(2, m.name).Bind(3, m.format).BindBlob(4, m.files_blob)
      .BindBlob(5, m.summary_blob).Bind(6, m.size_bytes);
  return s.StepInsert();
}

std::optional<ModelRecord> SqliteStorage::GetModel(const std::string& model_id) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "SELECT model_id, name, format, files, summary, size_bytes FROM models WHERE model_id=?");
  s.Bind(1, model_id);
  if (!s.Step()) return std::nullopt;
  return ModelRecord{s.Text(0), s.Text(1), s.Text(2), s.Text(3), s.Text(4), s.Int(5)};
}

bool SqliteStorage::CreateSession(const SessionRow& r) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "INSERT INTO sessions(session_id, model_id, last_sequence, record) VALUES(?,?,?,?)");
  s.Bind(1, r.session_id).Bind(2, r.model_id).Bind(3, r.last_sequence).BindBlob(4, r.record_blob);
  return s.StepInsert();
}

std::optional<SessionRow> SqliteStorage::GetSession(const std::string& session_id) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "SELECT session_id, model_id, last_sequence, record FROM sessions WHERE session_id=?");
  s.Bind(1, session_id);
  if (!s.Step()) return std::nullopt;
  return SessionRow{s.Text(0), s.Text(1), s.Int(2), s.Text(3)};
}

std::vector<SessionRow> SqliteStorage::ListSessions(const std::string& after_id, int limit) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_,
         "SELECT session_id, model_id, last_sequence, record FROM sessions WHERE session_id > ? "
         "ORDER BY session_id LIMIT ?");
  s.Bind(1, after_id).Bind(2, static_cast<int64_t>(limit));
  std::vector<SessionRow> rows;
  while (s.Step()) rows.push_back({s.Text(0), s.Text(1), s.Int(2), s.Text(3)});
  return rows;
}

int64_t SqliteStorage::CountSessions() {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "SELECT COUNT(*) FROM sessions");
  s.Step();
  return s.Int(0);
}

bool SqliteStorage::DeleteSession(const std::string& session_id) {
  std::lock_guard lock(db_mutex_);
  Exec(db_, "BEGIN IMMEDIATE");
  try {
    Stmt r(db_, "DELETE FROM results WHERE session_id=?");
    r.Bind(1, session_id);
    r.Step();
    Stmt s(db_, "DELETE FROM sessions WHERE session_id=?");
    s.Bind(1, session_id);
    s.Step();
    const bool existed = sqlite3_changes(db_) > 0;
    Exec(db_, "COMMIT");
    return existed;
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

bool SqliteStorage::UpdateSession(const SessionRow& r) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "UPDATE sessions SET last_sequence=?, record=? WHERE session_id=?");
  s.Bind(1, r.last_sequence).BindBlob(2, r.record_blob).Bind(3, r.session_id);
  s.Step();
  return sqlite3_changes(db_) > 0;
}

void Storage::CommitFrame(FrameCommit commit) {
  std::mutex mutex;
  std::condition_variable cv;
  bool finished = false;
  StoreError failure;
  CommitFrameAsync(std::move(commit), [&](const StoreError& error) {
    std::lock_guard lock(mutex);
    failure = error;
    finished = true;
    cv.notify_one();
  });
  std::unique_lock lock(mutex);
  cv.wait(lock, [&] { return finished; });
  if (failure.kind == StoreFailure::kUnavailable) throw StoreUnavailable(failure.message);
  if (!failure.empty()) throw Error(failure.message);
}

void SqliteStorage::CommitFrameAsync(FrameCommit commit, CommitDone done) {
  committer_->Submit(std::move(commit), std::move(done));
}

std::vector<StoreError> SqliteStorage::WriteGroup(const std::vector<const FrameCommit*>& group) {
  std::lock_guard lock(db_mutex_);
  Exec(db_, "BEGIN IMMEDIATE");
  try {
    Stmt result(db_, put_result_);
    Stmt session(db_, put_session_);
    Stmt trim(db_, trim_results_);
    for (const FrameCommit* c : group) {
      session.Bind(1, c->sequence).BindBlob(2, c->record_blob).Bind(3, c->session_id);
      session.Step();
      const bool exists = sqlite3_changes(db_) > 0;
      session.Reset();
      if (!exists) continue;  // deleted meanwhile: nothing to keep
      result.Bind(1, c->session_id).Bind(2, c->sequence).BindBlob(3, c->result_blob);
      result.Step();
      result.Reset();
      trim.Bind(1, c->session_id).Bind(2, c->session_id).Bind(3, static_cast<int64_t>(options_.history_size));
      trim.Step();
      trim.Reset();
    }
    Exec(db_, "COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  return std::vector<StoreError>(group.size());
}

std::optional<std::string> SqliteStorage::GetResult(const std::string& session_id, int64_t sequence) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "SELECT result FROM results WHERE session_id=? AND sequence=?");
  s.Bind(1, session_id).Bind(2, sequence);
  if (!s.Step()) return std::nullopt;
  return s.Text(0);
}

std::vector<std::pair<int64_t, std::string>> SqliteStorage::RecentResults(const std::string& session_id,
                                                                          int limit) {
  std::lock_guard lock(db_mutex_);
  Stmt s(db_, "SELECT sequence, result FROM results WHERE session_id=? ORDER BY sequence DESC LIMIT ?");
  s.Bind(1, session_id).Bind(2, static_cast<int64_t>(limit));
  std::vector<std::pair<int64_t, std::string>> out;
  while (s.Step()) out.emplace_back(s.Int(0), s.Text(1));
  return out;
}

StorageStats SqliteStorage::Stats() { return committer_->Stats(); }

}  // namespace ulysse::server
