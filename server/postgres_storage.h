#pragma once
// The shared store: PostgreSQL 15 through libpq, for several replicas of
// ulysse-server behind a proxy. Same contract as the SQLite store (a result
// is acknowledged only after its commit; commits are grouped, one
// transaction and one round trip per group) plus the leases of
// session_lease.h: each frame commit is written only if this replica still
// owns the session under the commit's epoch and the store still has the
// sequence the state followed (fencing). The schema is created and migrated
// at start (table ulysse_schema_version; docs/architecture.md has it).
// Frame images are never stored.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "server/group_committer.h"
#include "server/pg_connection.h"
#include "server/session_lease.h"
#include "server/storage.h"

namespace ulysse::server {

struct PostgresOptions {
  std::string replica_id;           // the owner name in leases
  std::chrono::milliseconds lease{2000};
  int history_size = 64;
  int max_group = 256;
  // At start the store may still be starting (compose, Kubernetes): retry
  // this long before giving up.
  std::chrono::milliseconds connect_timeout{30000};
};

class PostgresStorage final : public Storage, public LeaseStore {
 public:
  static constexpr int kSchemaVersion = 1;

  // Connects (retrying up to connect_timeout), then creates or migrates the
  // schema. Throws ulysse::Error: a bad URI, an unreachable store, a schema
  // newer than this server knows.
  PostgresStorage(const std::string& uri, const PostgresOptions& options);
  ~PostgresStorage() override;
  PostgresStorage(const PostgresStorage&) = delete;
  PostgresStorage& operator=(const PostgresStorage&) = delete;

  bool PutModel(const ModelRecord& model) override;
  std::optional<ModelRecord> GetModel(const std::string& model_id) override;
  bool CreateSession(const SessionRow& session) override;
  std::optional<SessionRow> GetSession(const std::string& session_id) override;
  std::vector<SessionRow> ListSessions(const std::string& after_id, int limit) override;
  int64_t CountSessions() override;
  bool DeleteSession(const std::string& session_id) override;
  bool UpdateSession(const SessionRow& session) override;
  void CommitFrameAsync(FrameCommit commit, CommitDone done) override;
  std::optional<std::string> GetResult(const std::string& session_id, int64_t sequence) override;
  std::vector<std::pair<int64_t, std::string>> RecentResults(const std::string& session_id, int limit) override;
  StorageStats Stats() override;
  bool Shared() const override { return true; }

  Grant AcquireLease(const std::string& session_id, bool force) override;
  std::vector<std::string> RenewLeases(const std::vector<std::pair<std::string, int64_t>>& held) override;
  void ReleaseLeases(const std::vector<std::pair<std::string, int64_t>>& held) override;
  bool Reachable(std::string* why) const override;
  void Probe() override;
  const std::string& replica_id() const override { return options_.replica_id; }

  // Where it is, without the password (logs).
  const std::string& display() const { return target_.display; }
  int SchemaVersion();

 private:
  void Migrate();
  std::vector<StoreError> WriteGroup(const std::vector<const FrameCommit*>& group);
  // Runs `fn` with the query connection (all but the committer's).
  template <typename Fn>
  auto WithQueries(Fn fn);
  void SetReachable(bool reachable, const std::string& why);

  PgTarget target_;
  PostgresOptions options_;
  mutable std::mutex reach_mutex_;
  bool reachable_ = true;
  std::atomic<bool> reachable_now_{true};
  std::string unreachable_why_;
  std::chrono::system_clock::time_point unreachable_since_{};
  std::mutex query_mutex_;
  std::unique_ptr<PgConnection> queries_;
  std::unique_ptr<PgConnection> commits_;  // the committer thread's alone
  std::unique_ptr<GroupCommitter> committer_;
};

}  // namespace ulysse::server
