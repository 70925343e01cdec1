#include "server/group_committer.h"

#include <pthread.h>

#include <utility>

namespace ulysse::server {

GroupCommitter::GroupCommitter(int max_group, WriteGroup write)
    : max_group_(std::max(1, max_group)), write_(std::move(write)) {
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "ulysse-commit");  // for top -H and per-thread CPU
    Loop();
  });
}

GroupCommitter::~GroupCommitter() { Stop(); }

void GroupCommitter::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void GroupCommitter::Submit(FrameCommit commit, Storage::CommitDone done) {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      queue_.push_back(Pending{std::move(commit), std::move(done)});
      cv_.notify_one();
      return;
    }
  }
  if (done) done("storage is closed");
}

StorageStats GroupCommitter::Stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::vector<StoreError> GroupCommitter::Write(const std::vector<Pending>& group) {
  std::vector<const FrameCommit*> commits;
  for (const Pending& p : group) {
    if (!p.commit.session_id.empty()) commits.push_back(&p.commit);
  }
  std::vector<StoreError> outcomes(group.size());
  if (commits.empty()) return outcomes;  // barriers only
  std::vector<StoreError> written;
  try {
    written = write_(commits);
  } catch (const StoreUnavailable& e) {
    written.assign(commits.size(), StoreError(e.what(), StoreFailure::kUnavailable));
  } catch (const std::exception& e) {
    written.assign(commits.size(), StoreError(*e.what() ? e.what() : "storage failure"));
  }
  written.resize(commits.size());
  // Back into call order. A barrier fails when a commit before it in the
  // group could not be written (a fenced or deleted session's commit is that
  // session's business), so that it never reports durable what was not.
  size_t next = 0;
  StoreError last_failure;
  for (size_t i = 0; i < group.size(); ++i) {
    if (group[i].commit.session_id.empty()) {
      outcomes[i] = last_failure;
    } else {
      outcomes[i] = written[next++];
      const StoreFailure kind = outcomes[i].kind;
      if (kind == StoreFailure::kUnavailable || kind == StoreFailure::kFailed) last_failure = outcomes[i];
    }
  }
  return outcomes;
}

void GroupCommitter::Loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, everything written
    std::vector<Pending> group;
    while (!queue_.empty() && static_cast<int>(group.size()) < max_group_) {
      group.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
    lock.unlock();
    const std::vector<StoreError> outcomes = Write(group);
    // Stats first: whoever is told a commit is durable must also find it counted.
    int64_t durable = 0;
    for (size_t i = 0; i < group.size(); ++i) {
      durable += !group[i].commit.session_id.empty() && outcomes[i].empty() ? 1 : 0;
    }
    {
      std::lock_guard stats_lock(mutex_);
      stats_.commits += durable;
      stats_.transactions += durable > 0 ? 1 : 0;
    }
    for (size_t i = 0; i < group.size(); ++i) {
      if (group[i].done) group[i].done(outcomes[i]);
    }
    lock.lock();
  }
}

}  // namespace ulysse::server
