#include "server/relocalization_queue.h"

#include <pthread.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace ulysse::server {

RelocalizationQueue::RelocalizationQueue(int max_queued) : max_queued_(max_queued) {
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "ulysse-reloc");  // for top -H and per-thread CPU
    // Below the workers: a relocalization uses the CPU the frames leave.
    setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
    Run();
  });
}

RelocalizationQueue::~RelocalizationQueue() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    jobs_.clear();
  }
  cv_.notify_all();
  thread_.join();
}

bool RelocalizationQueue::Submit(const std::string& key, std::function<void()> job) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || keys_.count(key) || static_cast<int>(jobs_.size()) >= max_queued_) return false;
    keys_.insert(key);
    jobs_.emplace_back(key, std::move(job));
  }
  cv_.notify_one();
  return true;
}

bool RelocalizationQueue::Busy(const std::string& key) const {
  std::lock_guard lock(mutex_);
  return keys_.count(key) > 0;
}

int RelocalizationQueue::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(jobs_.size());
}

void RelocalizationQueue::Run() {
  std::unique_lock lock(mutex_);
  while (true) {
    cv_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
    if (stopping_) return;
    auto [key, job] = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    try {
      job();
    } catch (...) {
      // A job reports its own failure; one that throws must not stop the queue.
    }
    lock.lock();
    keys_.erase(key);
  }
}

}  // namespace ulysse::server
