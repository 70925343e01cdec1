#include "server/postgres_storage.h"

#include <algorithm>
#include <cstdio>
#include <set>
#include <thread>

#include "server/log.h"

namespace ulysse::server {
namespace {

// Schema migrations, in order: the store is at version N once the first N
// have run. Never edit one that shipped; add the next.
const char* const kMigrations[] = {
    // 1: models, sessions with their lease, the bounded history of results.
    R"sql(
CREATE SEQUENCE ulysse_lease_epochs;
CREATE TABLE models (
  model_id text COLLATE "C" PRIMARY KEY,
  name text NOT NULL,
  format text NOT NULL,
  files bytea NOT NULL,
  summary bytea NOT NULL,
  size_bytes bigint NOT NULL,
  created_at timestamptz NOT NULL DEFAULT now()
);
CREATE TABLE sessions (
  session_id text COLLATE "C" PRIMARY KEY,
  model_id text COLLATE "C" NOT NULL REFERENCES models(model_id),
  last_sequence bigint NOT NULL,
  record bytea NOT NULL,
  owner text,
  epoch bigint NOT NULL DEFAULT 0,
  lease_expires_at timestamptz
);
CREATE INDEX sessions_by_owner ON sessions(owner) WHERE owner IS NOT NULL;
CREATE TABLE results (
  session_id text COLLATE "C" NOT NULL REFERENCES sessions(session_id) ON DELETE CASCADE,
  sequence bigint NOT NULL,
  result bytea NOT NULL,
  PRIMARY KEY (session_id, sequence)
);
)sql",
};
constexpr int kKnownVersions = sizeof(kMigrations) / sizeof(kMigrations[0]);
static_assert(kKnownVersions == PostgresStorage::kSchemaVersion);

// Any constant: replicas starting together migrate one at a time.
constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(7125110011)";

const PgStatement kSchemaVersionQuery{"ulysse_schema_version",
                                      "SELECT coalesce(max(version), 0)::int8 FROM ulysse_schema_version"};
const PgStatement kPutModel{"ulysse_put_model",
                            "INSERT INTO models(model_id, name, format, files, summary, size_bytes) "
                            "VALUES ($1, $2, $3, $4, $5, $6::int8) ON CONFLICT DO NOTHING RETURNING 1"};
const PgStatement kGetModel{"ulysse_get_model",
                            "SELECT model_id, name, format, files, summary, size_bytes FROM models WHERE model_id = $1"};
const PgStatement kCreateSession{
    "ulysse_create_session",
    "INSERT INTO sessions(session_id, model_id, last_sequence, record) "
    "SELECT $1::text, $2::text, $3::int8, $4::bytea WHERE EXISTS (SELECT 1 FROM models WHERE model_id = $2) "
    "ON CONFLICT DO NOTHING RETURNING 1"};
const PgStatement kGetSession{"ulysse_get_session",
                              "SELECT session_id, model_id, last_sequence, record FROM sessions WHERE session_id = $1"};
const PgStatement kListSessions{"ulysse_list_sessions",
                                "SELECT session_id, model_id, last_sequence, record FROM sessions "
                                "WHERE session_id > $1 ORDER BY session_id LIMIT $2::int8"};
const PgStatement kCountSessions{"ulysse_count_sessions", "SELECT count(*)::int8 FROM sessions"};
const PgStatement kDeleteSession{"ulysse_delete_session", "DELETE FROM sessions WHERE session_id = $1 RETURNING 1"};
const PgStatement kUpdateSession{"ulysse_update_session",
                                 "UPDATE sessions SET last_sequence = $2::int8, record = $3::bytea "
                                 "WHERE session_id = $1 RETURNING 1"};
const PgStatement kGetResult{"ulysse_get_result",
                             "SELECT result FROM results WHERE session_id = $1 AND sequence = $2::int8"};
const PgStatement kRecentResults{"ulysse_recent_results",
                                 "SELECT sequence, result FROM results WHERE session_id = $1 "
                                 "ORDER BY sequence DESC LIMIT $2::int8"};
// One frame: the state, written only under the writer's lease epoch and on
// top of the sequence it followed (fencing), which also extends the lease;
// its result; the history trimmed to the newest history_size (the CTEs see
// the rows as they were before the statement: the new result is not among
// them). The last columns say why nothing was written.
const PgStatement kCommitFrame{
    "ulysse_commit_frame",
    "WITH written AS ("
    "  UPDATE sessions SET last_sequence = $2::int8, record = $3::bytea,"
    "         lease_expires_at = now() + $7::int8 * interval '1 millisecond'"
    "  WHERE session_id = $1 AND owner = $4 AND epoch = $5::int8 AND last_sequence = $6::int8"
    "  RETURNING session_id),"
    " kept AS ("
    "  INSERT INTO results(session_id, sequence, result) SELECT session_id, $2::int8, $8::bytea FROM written"
    "  ON CONFLICT (session_id, sequence) DO UPDATE SET result = EXCLUDED.result RETURNING 1),"
    " trimmed AS ("
    "  DELETE FROM results WHERE session_id = $1 AND EXISTS (SELECT 1 FROM written) AND sequence <= ("
    "    SELECT sequence FROM results WHERE session_id = $1 ORDER BY sequence DESC OFFSET $9::int8 - 1 LIMIT 1)"
    "  RETURNING 1)"
    " SELECT (SELECT count(*) FROM written)::int8, s.owner, s.epoch, s.last_sequence"
    " FROM (SELECT 1) AS one LEFT JOIN sessions s ON s.session_id = $1"};
// Every new epoch comes from one sequence, so that none is ever used twice
// (not even for a session deleted and created again).
const PgStatement kAcquireLease{
    "ulysse_acquire_lease",
    "UPDATE sessions SET owner = $2, epoch = nextval('ulysse_lease_epochs'),"
    " lease_expires_at = now() + $3::int8 * interval '1 millisecond'"
    " WHERE session_id = $1 AND ($4::bool OR owner IS NULL OR owner = $2 OR lease_expires_at < now())"
    " RETURNING epoch"};
const PgStatement kLeaseHolder{
    "ulysse_lease_holder",
    "SELECT owner, greatest(0, extract(epoch FROM lease_expires_at - now()) * 1000)::int8"
    " FROM sessions WHERE session_id = $1"};
// Renewing and releasing lock many rows at once: rows that a transaction
// holds (this replica's group commit, which extends them anyway, or another
// replica's takeover) are skipped instead of waited for, so that two such
// statements can never deadlock. Renewal returns the leases found lost.
const PgStatement kRenewLeases{
    "ulysse_renew_leases",
    "WITH held(id, epoch) AS (SELECT * FROM unnest($3::text[], $4::int8[])),"
    " mine AS (SELECT s.session_id FROM sessions s JOIN held ON s.session_id = held.id AND s.epoch = held.epoch"
    "          WHERE s.owner = $1 ORDER BY s.session_id FOR UPDATE OF s SKIP LOCKED),"
    " renewed AS (UPDATE sessions s SET lease_expires_at = now() + $2::int8 * interval '1 millisecond'"
    "             FROM mine WHERE s.session_id = mine.session_id RETURNING 1)"
    " SELECT held.id FROM held WHERE NOT EXISTS (SELECT 1 FROM sessions s"
    "   WHERE s.session_id = held.id AND s.epoch = held.epoch AND s.owner = $1)"};
const PgStatement kReleaseLeases{
    "ulysse_release_leases",
    "WITH held(id, epoch) AS (SELECT * FROM unnest($2::text[], $3::int8[])),"
    " mine AS (SELECT s.session_id FROM sessions s JOIN held ON s.session_id = held.id AND s.epoch = held.epoch"
    "          WHERE s.owner = $1 ORDER BY s.session_id FOR UPDATE OF s SKIP LOCKED)"
    " UPDATE sessions s SET owner = NULL, lease_expires_at = NULL FROM mine WHERE s.session_id = mine.session_id"};
const PgStatement kReleaseAllLeases{"ulysse_release_all_leases",
                                    "UPDATE sessions SET owner = NULL, lease_expires_at = NULL WHERE owner = $1"};
const PgStatement kProbe{"ulysse_probe", "SELECT 1::int8"};

// A text[] or int8[] literal: {"a","b"} / {1,2}.
std::string TextArray(const std::vector<std::pair<std::string, int64_t>>& held) {
  std::string s = "{";
  for (size_t i = 0; i < held.size(); ++i) {
    if (i) s += ',';
    s += '"';
    for (char c : held[i].first) {
      if (c == '"' || c == '\\') s += '\\';
      s += c;
    }
    s += '"';
  }
  return s + "}";
}
std::string EpochArray(const std::vector<std::pair<std::string, int64_t>>& held) {
  std::string s = "{";
  for (size_t i = 0; i < held.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(held[i].second);
  }
  return s + "}";
}

SessionRow RowAt(const PgResult& r, int i) { return {r.Bytes(i, 0), r.Bytes(i, 1), r.Int(i, 2), r.Bytes(i, 3)}; }

}  // namespace

PostgresStorage::PostgresStorage(const std::string& uri, const PostgresOptions& options)
    : target_(ParsePgUri(uri)), options_(options) {
  if (options_.replica_id.empty()) throw Error("--replica-id: must not be empty with --store");
  auto on_reachable = [this](bool reachable, const std::string& why) { SetReachable(reachable, why); };
  queries_ = std::make_unique<PgConnection>(target_, on_reachable);
  commits_ = std::make_unique<PgConnection>(target_, on_reachable);
  const auto deadline = std::chrono::steady_clock::now() + options_.connect_timeout;
  for (int attempt = 1;; ++attempt) {
    try {
      Migrate();
      break;
    } catch (const StoreUnavailable& e) {
      if (std::chrono::steady_clock::now() >= deadline) {
        throw Error("--store: cannot reach " + target_.display + " within " +
                    std::to_string(options_.connect_timeout.count() / 1000) + " s: " + e.what());
      }
      if (attempt == 1) LogWarn("store_waiting", {{"store", target_.display}, {"what", e.what()}});
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  }
  committer_ = std::make_unique<GroupCommitter>(
      options_.max_group, [this](const std::vector<const FrameCommit*>& group) { return WriteGroup(group); });
}

PostgresStorage::~PostgresStorage() { committer_->Stop(); }

void PostgresStorage::SetReachable(bool reachable, const std::string& why) {
  if (reachable && reachable_now_.load(std::memory_order_relaxed)) return;  // every round trip comes here
  std::lock_guard lock(reach_mutex_);
  if (!reachable) unreachable_why_ = why;
  if (reachable == reachable_) return;
  if (reachable) {
    LogInfo("store_back", {{"store", target_.display}});
  } else {
    unreachable_since_ = std::chrono::system_clock::now();
    LogWarn("store_lost", {{"store", target_.display}, {"what", why}});
  }
  reachable_ = reachable;
  reachable_now_ = reachable;
}

bool PostgresStorage::Reachable(std::string* why) const {
  std::lock_guard lock(reach_mutex_);
  if (!reachable_ && why) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::system_clock::now() - unreachable_since_).count();
    char since[32];
    std::snprintf(since, sizeof since, "%.1f", seconds);
    *why = "the store is unreachable since " + std::string(since) + " s (" + unreachable_why_ + ")";
  }
  return reachable_;
}

template <typename Fn>
auto PostgresStorage::WithQueries(Fn fn) {
  std::lock_guard lock(query_mutex_);
  return fn(*queries_);
}

void PostgresStorage::Migrate() {
  WithQueries([&](PgConnection& c) {
    try {
      c.ExecScript("begin migration", "BEGIN");
      c.ExecScript("schema version table", std::string(kMigrationLock) +
                                               "; CREATE TABLE IF NOT EXISTS ulysse_schema_version ("
                                               "version integer PRIMARY KEY, applied_at timestamptz NOT NULL "
                                               "DEFAULT now())");
      const int64_t current = c.Exec(kSchemaVersionQuery).Int(0, 0);
      if (current > kKnownVersions) {
        throw Error("--store: " + target_.display + " has schema version " + std::to_string(current) +
                    ", newer than this server's " + std::to_string(kKnownVersions) + ": upgrade ulysse-server");
      }
      for (int v = static_cast<int>(current) + 1; v <= kKnownVersions; ++v) {
        c.ExecScript("migration " + std::to_string(v), std::string(kMigrations[v - 1]) +
                                                           "; INSERT INTO ulysse_schema_version(version) VALUES (" +
                                                           std::to_string(v) + ")");
      }
      c.ExecScript("commit migration", "COMMIT");
      if (current < kKnownVersions) {
        LogInfo("store_migrated", {{"store", target_.display}, {"from", current}, {"to", kKnownVersions}});
      }
    } catch (...) {
      c.Close();  // rolls the transaction back
      throw;
    }
  });
}

int PostgresStorage::SchemaVersion() {
  return static_cast<int>(WithQueries([&](PgConnection& c) { return c.Exec(kSchemaVersionQuery).Int(0, 0); }));
}

bool PostgresStorage::PutModel(const ModelRecord& m) {
  return WithQueries([&](PgConnection& c) {
    return c.Exec(kPutModel, {PgParam::Text(m.model_id), PgParam::Text(m.name), PgParam::Text(m.format),
                              PgParam::Blob(m.files_blob), PgParam::Blob(m.summary_blob), PgParam::Int(m.size_bytes)})
               .Rows() == 1;
  });
}

std::optional<ModelRecord> PostgresStorage::GetModel(const std::string& model_id) {
  return WithQueries([&](PgConnection& c) -> std::optional<ModelRecord> {
    const PgResult r = c.Exec(kGetModel, {PgParam::Text(model_id)});
    if (r.Rows() == 0) return std::nullopt;
    return ModelRecord{r.Bytes(0, 0), r.Bytes(0, 1), r.Bytes(0, 2), r.Bytes(0, 3), r.Bytes(0, 4), r.Int(0, 5)};
  });
}

bool PostgresStorage::CreateSession(const SessionRow& s) {
  return WithQueries([&](PgConnection& c) {
    return c.Exec(kCreateSession, {PgParam::Text(s.session_id), PgParam::Text(s.model_id),
                                   PgParam::Int(s.last_sequence), PgParam::Blob(s.record_blob)})
               .Rows() == 1;
  });
}

std::optional<SessionRow> PostgresStorage::GetSession(const std::string& session_id) {
  return WithQueries([&](PgConnection& c) -> std::optional<SessionRow> {
    const PgResult r = c.Exec(kGetSession, {PgParam::Text(session_id)});
    if (r.Rows() == 0) return std::nullopt;
    return RowAt(r, 0);
  });
}

std::vector<SessionRow> PostgresStorage::ListSessions(const std::string& after_id, int limit) {
  return WithQueries([&](PgConnection& c) {
    const PgResult r = c.Exec(kListSessions, {PgParam::Text(after_id), PgParam::Int(limit)});
    std::vector<SessionRow> rows;
    for (int i = 0; i < r.Rows(); ++i) rows.push_back(RowAt(r, i));
    return rows;
  });
}

int64_t PostgresStorage::CountSessions() {
  return WithQueries([&](PgConnection& c) { return c.Exec(kCountSessions).Int(0, 0); });
}

bool PostgresStorage::DeleteSession(const std::string& session_id) {
  return WithQueries([&](PgConnection& c) { return c.Exec(kDeleteSession, {PgParam::Text(session_id)}).Rows() == 1; });
}

bool PostgresStorage::UpdateSession(const SessionRow& s) {
  return WithQueries([&](PgConnection& c) {
    return c.Exec(kUpdateSession, {PgParam::Text(s.session_id), PgParam::Int(s.last_sequence),
                                   PgParam::Blob(s.record_blob)})
               .Rows() == 1;
  });
}

std::optional<std::string> PostgresStorage::GetResult(const std::string& session_id, int64_t sequence) {
  return WithQueries([&](PgConnection& c) -> std::optional<std::string> {
    const PgResult r = c.Exec(kGetResult, {PgParam::Text(session_id), PgParam::Int(sequence)});
    if (r.Rows() == 0) return std::nullopt;
    return r.Bytes(0, 0);
  });
}

std::vector<std::pair<int64_t, std::string>> PostgresStorage::RecentResults(const std::string& session_id,
                                                                            int limit) {
  return WithQueries([&](PgConnection& c) {
    const PgResult r = c.Exec(kRecentResults, {PgParam::Text(session_id), PgParam::Int(limit)});
    std::vector<std::pair<int64_t, std::string>> out;
    for (int i = 0; i < r.Rows(); ++i) out.emplace_back(r.Int(i, 0), r.Bytes(i, 1));
    return out;
  });
}

void PostgresStorage::CommitFrameAsync(FrameCommit commit, CommitDone done) {
  committer_->Submit(std::move(commit), std::move(done));
}

StorageStats PostgresStorage::Stats() { return committer_->Stats(); }

std::vector<StoreError> PostgresStorage::WriteGroup(const std::vector<const FrameCommit*>& call_order) {
  // Rows are locked in session order (each session's commits still in call
  // order), as every other replica's group does: two groups never deadlock.
  std::vector<size_t> order(call_order.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return call_order[a]->session_id < call_order[b]->session_id; });
  std::vector<const FrameCommit*> group;
  for (size_t i : order) group.push_back(call_order[i]);
  std::vector<std::pair<PgStatement, std::vector<PgParam>>> batch;
  batch.reserve(group.size());
  for (const FrameCommit* c : group) {
    batch.push_back({kCommitFrame,
                     {PgParam::Text(c->session_id), PgParam::Int(c->sequence), PgParam::Blob(c->record_blob),
                      PgParam::Text(options_.replica_id), PgParam::Int(c->epoch), PgParam::Int(c->previous_sequence),
                      PgParam::Int(options_.lease.count()), PgParam::Blob(c->result_blob),
                      PgParam::Int(options_.history_size)}});
  }
  const std::vector<PgResult> results = commits_->Transaction(batch);
  std::vector<StoreError> outcomes(group.size());
  for (size_t i = 0; i < group.size(); ++i) {
    const PgResult& r = results[i];
    const FrameCommit& c = *group[i];
    if (r.Int(0, 0) == 1) continue;
    const std::string session = "session '" + c.session_id + "'";
    if (r.Null(0, 2)) {
      outcomes[i] = StoreError(session + " was deleted", StoreFailure::kGone);
    } else if (r.Null(0, 1) || r.Bytes(0, 1) != options_.replica_id || r.Int(0, 2) != c.epoch) {
      std::string owner = "no replica";
      if (!r.Null(0, 1)) owner = std::string("'").append(r.Bytes(0, 1)).append("'");
      outcomes[i] = StoreError(session + " is no longer this replica's ('" + options_.replica_id + "', epoch " +
                                   std::to_string(c.epoch) + "): the store gives it to " + owner +
                                   ", epoch " + std::to_string(r.Int(0, 2)) + "; frame " +
                                   std::to_string(c.sequence) + " was not written",
                               StoreFailure::kFenced);
    } else if (r.Int(0, 3) != c.previous_sequence) {
      outcomes[i] = StoreError(session + ": the store's last frame is " + std::to_string(r.Int(0, 3)) +
                                   ", this replica's state followed frame " + std::to_string(c.previous_sequence) +
                                   "; frame " + std::to_string(c.sequence) + " was not written",
                               StoreFailure::kFenced);
    } else {
      outcomes[i] = StoreError(session + " was taken over while frame " + std::to_string(c.sequence) +
                                   " was being written; it was not",
                               StoreFailure::kFenced);
    }
  }
  // Back into call order.
  std::vector<StoreError> in_call_order(call_order.size());
  for (size_t i = 0; i < group.size(); ++i) in_call_order[order[i]] = std::move(outcomes[i]);
  return in_call_order;
}

LeaseStore::Grant PostgresStorage::AcquireLease(const std::string& session_id, bool force) {
  return WithQueries([&](PgConnection& c) {
    Grant grant;
    // Twice at most: a lease released between the two statements is free.
    for (int attempt = 0; attempt < 2; ++attempt) {
      const PgResult taken = c.Exec(kAcquireLease, {PgParam::Text(session_id), PgParam::Text(options_.replica_id),
                                                    PgParam::Int(options_.lease.count()),
                                                    PgParam::Text(force ? "true" : "false")});
      if (taken.Rows() == 1) {
        grant.exists = grant.granted = true;
        grant.epoch = taken.Int(0, 0);
        return grant;
      }
      const PgResult holder = c.Exec(kLeaseHolder, {PgParam::Text(session_id)});
      if (holder.Rows() == 0) return grant;  // no such session
      grant.exists = true;
      if (holder.Null(0, 0)) continue;
      grant.holder = holder.Bytes(0, 0);
      grant.holder_ms_left = holder.Null(0, 1) ? 0 : holder.Int(0, 1);
      return grant;
    }
    return grant;
  });
}

std::vector<std::string> PostgresStorage::RenewLeases(const std::vector<std::pair<std::string, int64_t>>& held) {
  return WithQueries([&](PgConnection& c) {
    const PgResult r = c.Exec(kRenewLeases, {PgParam::Text(options_.replica_id), PgParam::Int(options_.lease.count()),
                                             PgParam::Text(TextArray(held)), PgParam::Text(EpochArray(held))});
    std::vector<std::string> lost;
    for (int i = 0; i < r.Rows(); ++i) lost.push_back(r.Bytes(i, 0));
    return lost;
  });
}

void PostgresStorage::ReleaseLeases(const std::vector<std::pair<std::string, int64_t>>& held) {
  WithQueries([&](PgConnection& c) {
    if (held.empty()) {
      c.Exec(kReleaseAllLeases, {PgParam::Text(options_.replica_id)});
    } else {
      c.Exec(kReleaseLeases, {PgParam::Text(options_.replica_id), PgParam::Text(TextArray(held)),
                              PgParam::Text(EpochArray(held))});
    }
    return 0;
  });
}

void PostgresStorage::Probe() {
  WithQueries([&](PgConnection& c) { return c.Exec(kProbe).Rows(); });
}

}  // namespace ulysse::server
