#pragma once
// The embedded store: one SQLite file in WAL mode. Frame commits are grouped:
// a committer thread writes every commit queued meanwhile in one transaction
// and wakes their callers once it is durable.
#include <sqlite3.h>

#include <filesystem>
#include <memory>
#include <mutex>

#include "server/group_committer.h"
#include "server/storage.h"

namespace ulysse::server {

struct SqliteOptions {
  // FULL: a commit survives power loss (fsync of the WAL). NORMAL: survives
  // a process crash (kill -9), not a power loss; cheaper.
  bool synchronous_full = true;
  int history_size = 64;        // results kept per session
  int max_group = 256;          // frame commits per transaction at most
  int cache_mib = 64;           // SQLite page cache (the default 2 MiB re-reads pages per commit)
};

class SqliteStorage final : public Storage {
 public:
  // Opens or creates the database; throws ulysse::Error naming the file.
  SqliteStorage(const std::filesystem::path& file, const SqliteOptions& options = {});
  ~SqliteStorage() override;
  SqliteStorage(const SqliteStorage&) = delete;
  SqliteStorage& operator=(const SqliteStorage&) = delete;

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
  std::vector<std::pair<int64_t, std::string>> RecentResults(const std::string& session_id,
                                                             int limit) override;
  StorageStats Stats() override;

 private:
  std::vector<StoreError> WriteGroup(const std::vector<const FrameCommit*>& group);
  void FinalizeStatements();

  SqliteOptions options_;
  std::filesystem::path file_;
  sqlite3* db_ = nullptr;
  std::mutex db_mutex_;  // one connection, serialized
  // The committer's statements, prepared once.
  sqlite3_stmt* put_result_ = nullptr;
  sqlite3_stmt* put_session_ = nullptr;
  sqlite3_stmt* trim_results_ = nullptr;
  std::unique_ptr<GroupCommitter> committer_;
};

}  // namespace ulysse::server
