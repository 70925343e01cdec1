#include "server/worker_pool.h"

namespace ulysse::server {

WorkerPool::WorkerPool(int threads, int max_queued) : max_queued_(max_queued) {
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { Loop(); });
}

WorkerPool::~WorkerPool() { Shutdown(); }

bool WorkerPool::Submit(const std::string& key, std::function<void()> task) {
  return Submit(key, TimedTask([task = std::move(task)](Clock::duration) { task(); }));
}

bool WorkerPool::Submit(const std::string& key, TimedTask task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || queued_ >= max_queued_) return false;
    ++queued_;
    if (key.empty()) {
      unordered_.push_back({std::move(task), Clock::now()});
    } else {
      auto& strand = strands_[key];
      if (!strand) {
        strand = std::make_shared<Strand>();
        strand->key = key;
      }
      strand->tasks.push_back(std::move(task));
      if (!strand->scheduled) {
        strand->scheduled = true;
        strand->ready_since = Clock::now();
        ready_.push_back(strand);
      }
    }
  }
  cv_.notify_one();
  return true;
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
    TimedTask task;
    Clock::time_point next_in_line;
    std::shared_ptr<Strand> strand;
    // Alternate fairly: ordered strands first, then unordered tasks.
    if (!ready_.empty()) {
      strand = ready_.front();
      ready_.pop_front();
      task = std::move(strand->tasks.front());
      strand->tasks.pop_front();
      next_in_line = strand->ready_since;
    } else {
      task = std::move(unordered_.front().task);
      next_in_line = unordered_.front().queued_at;
      unordered_.pop_front();
    }
    --queued_;
    lock.unlock();
    task(Clock::now() - next_in_line);
    task = nullptr;
    lock.lock();
    if (strand) {
      if (strand->tasks.empty()) {
        strand->scheduled = false;
        // Drop the strand when idle so that the map does not grow forever.
        auto it = strands_.find(strand->key);
        if (it != strands_.end() && it->second == strand) strands_.erase(it);
      } else {
        strand->ready_since = Clock::now();
        ready_.push_back(strand);
        cv_.notify_one();
      }
    }
    if (stopping_ && queued_ == 0) cv_.notify_all();
  }
}

}  // namespace ulysse::server
