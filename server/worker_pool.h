#pragma once
// A fixed set of worker threads with a bounded queue. Tasks with the same key
// (a session id) run one at a time in submission order; different keys run
// in parallel. Keys take turns (one task each) so that one busy session does
// not starve the others. Nothing here knows about gRPC.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

namespace ulysse::server {

class WorkerPool {
 public:
  using Clock = std::chrono::steady_clock;
  // A task told how long it waited for a worker once it was next in line:
  // since it reached the front of its key's strand (or was queued, without a
  // key). That is the pool's backlog; the time spent behind earlier tasks of
  // the same key is the submitter's own doing and is not counted.
  using TimedTask = std::function<void(Clock::duration waited_for_worker)>;

  WorkerPool(int threads, int max_queued);
  ~WorkerPool();  // Shutdown()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues `task` under `key` (empty: no ordering). False when `max_queued`
  // tasks are already waiting or the pool is shut down: the caller answers
  // RESOURCE_EXHAUSTED (or UNAVAILABLE) and the task is dropped.
  bool Submit(const std::string& key, TimedTask task);
  bool Submit(const std::string& key, std::function<void()> task);
  // Tasks queued, not yet started.
  int Queued() const;
  // Runs every queued task, then stops the threads. Idempotent.
  void Shutdown();

 private:
  struct Strand {
    std::deque<TimedTask> tasks;
    std::string key;
    bool scheduled = false;  // in ready_ or running
    Clock::time_point ready_since;  // when its front task became next in line
  };
  struct Unordered {
    TimedTask task;
    Clock::time_point queued_at;
  };
  void Loop();

  const int max_queued_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::unordered_map<std::string, std::shared_ptr<Strand>> strands_;
  std::deque<std::shared_ptr<Strand>> ready_;
  std::deque<Unordered> unordered_;
  int queued_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace ulysse::server
