#include "server/worker_pool.h"

#include <pthread.h>

#include <algorithm>
#include <chrono>

namespace ulysse::server {

WorkerPool::WorkerPool(int threads, int max_queued) : max_queued_(max_queued), thread_count_(std::max(1, threads)) {
  for (int i = 0; i < thread_count_; ++i) {
    threads_.emplace_back([this] {
      pthread_setname_np(pthread_self(), "ulysse-worker");  // for top -H and per-thread CPU
      Loop();
    });
  }
}

WorkerPool::~WorkerPool() { Shutdown(); }

WorkerPool::Admission WorkerPool::Submit(const std::string& key, std::function<void()> task, double max_wait_ms) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return Admission::kStopped;
    if (queued_ >= max_queued_) return Admission::kFull;
    auto it = key.empty() ? strands_.end() : strands_.find(key);
    if (max_wait_ms > 0) {
      const int own = it != strands_.end() ? static_cast<int>(it->second->tasks.size()) : 0;
      const double ahead_ms = queued_ * mean_task_ms_ / thread_count_;
      if (queued_ > own && ahead_ms > max_wait_ms) {
        if (key.empty()) return Admission::kOverloaded;
        int& refused = refused_in_a_row_[key];
        const bool priority = refused >= kRefusalsBeforePriority && ahead_ms <= 2 * max_wait_ms;
        if (!priority && refused < kMaxRefusedInARow) {
          ++refused;
          return Admission::kOverloaded;
        }
      }
      if (!key.empty()) refused_in_a_row_.erase(key);
    }
    ++queued_;
    if (key.empty()) {
      unordered_.push_back({std::move(task), max_wait_ms > 0});
    } else {
      if (it == strands_.end()) {
        it = strands_.emplace(key, std::make_shared<Strand>()).first;
        it->second->key = key;
      }
      Strand& strand = *it->second;
      strand.tasks.push_back({std::move(task), max_wait_ms > 0});
      if (!strand.scheduled) {
        strand.scheduled = true;
        ready_.push_back(it->second);
      }
    }
  }
  cv_.notify_one();
  return Admission::kQueued;
}

double WorkerPool::MeanTaskMs() const {
  std::lock_guard lock(mutex_);
  return mean_task_ms_;
}

int WorkerPool::Queued() const {
  std::lock_guard lock(mutex_);
  return queued_;
}

void WorkerPool::Shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void WorkerPool::Loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [&] { return !ready_.empty() || !unordered_.empty() || (stopping_ && queued_ == 0); });
    if (ready_.empty() && unordered_.empty()) return;  // stopping and drained
    Task task;
    std::shared_ptr<Strand> strand;
    // Alternate fairly: ordered strands first, then unordered tasks.
    if (!ready_.empty()) {
      strand = ready_.front();
      ready_.pop_front();
      task = std::move(strand->tasks.front());
      strand->tasks.pop_front();
    } else {
      task = std::move(unordered_.front());
      unordered_.pop_front();
    }
    --queued_;
    lock.unlock();
    const auto t0 = std::chrono::steady_clock::now();
    task.run();
    task.run = nullptr;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    lock.lock();
    // A short memory (about the last 20 tasks): the estimate follows a change
    // of load within a fraction of a second at hundreds of frames a second.
    if (task.timed) mean_task_ms_ = mean_task_ms_ == 0 ? ms : 0.95 * mean_task_ms_ + 0.05 * ms;
    if (strand) {
      if (strand->tasks.empty()) {
        strand->scheduled = false;
        // Drop the strand when idle so that the map does not grow forever.
        auto it = strands_.find(strand->key);
        if (it != strands_.end() && it->second == strand) strands_.erase(it);
      } else {
        ready_.push_back(strand);
        cv_.notify_one();
      }
    }
    if (stopping_ && queued_ == 0) cv_.notify_all();
  }
}

}  // namespace ulysse::server
