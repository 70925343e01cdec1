#pragma once
// The committer thread of a store: frame commits are applied in call order,
// and those queued while a transaction runs go together into the next one
// (group commit); their callers are told once the group is durable. Used by
// the SQLite and the PostgreSQL stores, which only supply the writing.
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "server/storage.h"

namespace ulysse::server {

class GroupCommitter {
 public:
  // Writes one group (never empty, no barriers) in one transaction and
  // returns one outcome per commit, or throws: every commit of the group then
  // fails with the exception's message (StoreUnavailable: kUnavailable).
  using WriteGroup = std::function<std::vector<StoreError>(const std::vector<const FrameCommit*>& group)>;

  GroupCommitter(int max_group, WriteGroup write);
  ~GroupCommitter();  // Stop()
  GroupCommitter(const GroupCommitter&) = delete;
  GroupCommitter& operator=(const GroupCommitter&) = delete;

  // Storage::CommitFrameAsync: a commit without session_id is a barrier.
  void Submit(FrameCommit commit, Storage::CommitDone done);
  StorageStats Stats() const;
  // Writes what is queued, then stops the thread; later commits fail with
  // "storage is closed". Idempotent.
  void Stop();

 private:
  struct Pending {
    FrameCommit commit;
    Storage::CommitDone done;
  };
  void Loop();
  std::vector<StoreError> Write(const std::vector<Pending>& group);

  const int max_group_;
  WriteGroup write_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Pending> queue_;
  bool stopping_ = false;
  StorageStats stats_;
  std::thread thread_;
};

}  // namespace ulysse::server
