#pragma once
// A fixed set of worker threads with a bounded queue. Tasks with the same key
// (a session id) run one at a time in submission order; different keys run
// in parallel. Keys take turns (one task each) so that one busy session does
// not starve the others. Nothing here knows about gRPC.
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
  WorkerPool(int threads, int max_queued);
  ~WorkerPool();  // Shutdown()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  enum class Admission {
    kQueued,
    kFull,        // max_queued tasks already waiting
    kOverloaded,  // the work queued ahead would delay it past the limit
    kStopped,     // shut down
  };
  // Queues `task` under `key` (empty: no ordering). Anything but kQueued
  // drops the task; the caller answers RESOURCE_EXHAUSTED (or UNAVAILABLE).
  // With `max_wait_ms` > 0 the task is also refused (kOverloaded) when the
  // work queued ahead of it is estimated (queued tasks x the recent mean time
  // of such limited tasks / threads) to exceed that, and some of it belongs
  // to other keys: a key that queues work only behind itself is not over
  // anyone's capacity. Only limited tasks (frames) feed the mean: a rare slow
  // administrative task would otherwise make the next frames look expensive.
  // No key starves: one refused kRefusalsBeforePriority times in a row is
  // admitted while the estimate stays under twice the limit, and one refused
  // kMaxRefusedInARow times in a row is admitted whatever the estimate (only a
  // full queue still refuses it). Robots whose frames come when the queue is
  // longest would otherwise lose most of them, and a robot that misses a long
  // stretch of frames loses its track: the tracker bridges a gap of 5 frames
  // (the airlock run at stride 5: 8.8 mm mean error), not of 8 (104 mm), and a
  // late answer is worth more to a robot than a lost track.
  static constexpr int kRefusalsBeforePriority = 2;
  static constexpr int kMaxRefusedInARow = 4;
  Admission Submit(const std::string& key, std::function<void()> task, double max_wait_ms = 0);
  // Tasks queued, not yet started.
  int Queued() const;
  // The recent mean run time of a task submitted with a limit (exponential
  // average), ms.
  double MeanTaskMs() const;
  // Runs every queued task, then stops the threads. Idempotent.
  void Shutdown();

 private:
  struct Task {
    std::function<void()> run;
    bool timed = false;  // submitted with a wait limit: feeds mean_task_ms_
  };
  struct Strand {
    std::deque<Task> tasks;
    std::string key;
    bool scheduled = false;  // in ready_ or running
  };
  void Loop();

  const int max_queued_;
  int thread_count_ = 1;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::unordered_map<std::string, std::shared_ptr<Strand>> strands_;
  std::deque<std::shared_ptr<Strand>> ready_;
  std::deque<Task> unordered_;
  int queued_ = 0;
  // Keys whose last limited tasks were refused, and how many in a row (a key
  // leaves at its next admission: only the keys being refused are here).
  std::unordered_map<std::string, int> refused_in_a_row_;
  double mean_task_ms_ = 0;  // 0 until a task ran
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace ulysse::server
