#pragma once
// Global localizations off the frame workers: one thread at low priority
// (nice 10, so that tracking, gRPC and commits go first) runs them one at a
// time, at most one per session queued or running. A session keeps getting
// answers while its relocalization runs; the next frame after it finishes
// adopts the answer (core/tracking/localizer.h, deferred mode).
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <thread>

namespace ulysse::server {

class RelocalizationQueue {
 public:
  explicit RelocalizationQueue(int max_queued = 64);
  ~RelocalizationQueue();  // runs nothing more; waits for the job in hand

  // Queues `job` for `key` (a session id); false when that key already has a
  // job queued or running, or the queue is full.
  bool Submit(const std::string& key, std::function<void()> job);
  bool Busy(const std::string& key) const;
  int queued() const;

 private:
  void Run();

  const int max_queued_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<std::string, std::function<void()>>> jobs_;
  std::set<std::string> keys_;  // queued or running
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace ulysse::server
