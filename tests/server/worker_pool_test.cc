// WorkerPool: per-key order, parallelism across keys, bounded queue, and
// admission under a wait limit (load shedding).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "server/worker_pool.h"

namespace ulysse::server {
namespace {

bool Queued(WorkerPool::Admission a) { return a == WorkerPool::Admission::kQueued; }

// Keeps one worker busy with an unlimited task of `key` until Release() (or
// destruction); the constructor returns once the task runs.
class BusyWorker {
 public:
  BusyWorker(WorkerPool& pool, const std::string& key) : state_(std::make_shared<State>()) {
    EXPECT_TRUE(Queued(pool.Submit(key, [state = state_] {
      state->started = true;
      while (!state->release) std::this_thread::yield();
    })));
    while (!state_->started) std::this_thread::yield();
  }
  ~BusyWorker() { Release(); }
  void Release() { state_->release = true; }

 private:
  struct State {
    std::atomic<bool> started{false}, release{false};
  };
  std::shared_ptr<State> state_;  // shared with the task, which may outlive this
};

TEST(WorkerPool, TasksOfOneKeyRunInOrderOneAtATime) {
  WorkerPool pool(4, 1000);
  std::mutex mutex;
  std::vector<int> order;
  std::atomic<int> running{0};
  std::atomic<bool> overlap{false};
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(Queued(pool.Submit("session", [&, i] {
      if (running.fetch_add(1) != 0) overlap = true;
      {
        std::lock_guard lock(mutex);
        order.push_back(i);
      }
      running.fetch_sub(1);
    })));
  }
  pool.Shutdown();  // runs everything queued
  EXPECT_FALSE(overlap);
  ASSERT_EQ(order.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(order[i], i);
}

TEST(WorkerPool, DifferentKeysRunInParallel) {
  WorkerPool pool(2, 100);
  std::atomic<int> arrived{0};
  std::atomic<bool> both{false};
  for (const char* key : {"a", "b"}) {
    ASSERT_TRUE(Queued(pool.Submit(key, [&] {
      arrived.fetch_add(1);
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (arrived.load() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
      if (arrived.load() == 2) both = true;
    })));
  }
  pool.Shutdown();
  EXPECT_TRUE(both);  // each waited for the other: they ran at the same time
}

TEST(WorkerPool, FullQueueRefusesInsteadOfGrowing) {
  WorkerPool pool(1, 3);
  BusyWorker busy(pool, "a");  // the worker is busy; the queue is empty
  EXPECT_EQ(pool.Submit("a", [] {}), WorkerPool::Admission::kQueued);
  EXPECT_EQ(pool.Submit("b", [] {}), WorkerPool::Admission::kQueued);
  EXPECT_EQ(pool.Submit("", [] {}), WorkerPool::Admission::kQueued);
  EXPECT_EQ(pool.Queued(), 3);
  EXPECT_EQ(pool.Submit("c", [] {}), WorkerPool::Admission::kFull);
  busy.Release();
  pool.Shutdown();
  EXPECT_EQ(pool.Queued(), 0);
  EXPECT_EQ(pool.Submit("a", [] {}), WorkerPool::Admission::kStopped);
}

// Admission with a wait limit: refused (kOverloaded) only when the work
// queued ahead, estimated from the recent task times, is over the limit and
// some of it is other keys'. A key queuing only behind itself is admitted.
TEST(WorkerPool, OverloadRefusesOnlyWhenOthersWorkIsAhead) {
  WorkerPool pool(1, 100);
  // An unlimited slow task does not count; a limited one does.
  ASSERT_EQ(pool.Submit("admin", [] { std::this_thread::sleep_for(std::chrono::milliseconds(300)); }),
            WorkerPool::Admission::kQueued);
  ASSERT_EQ(pool.Submit("warm", [] { std::this_thread::sleep_for(std::chrono::milliseconds(50)); }, 1000),
            WorkerPool::Admission::kQueued);
  BusyWorker busy(pool, "a");  // "warm" ran: the mean task time is >= 50 ms
  EXPECT_GE(pool.MeanTaskMs(), 50.0);
  EXPECT_LT(pool.MeanTaskMs(), 300.0) << "the unlimited task is not in the mean";
  ASSERT_EQ(pool.Submit("b", [] {}, 10), WorkerPool::Admission::kQueued);  // nothing queued ahead
  // One task (b's) queued ahead, about 50 ms: over a 10 ms limit for c...
  EXPECT_EQ(pool.Submit("c", [] {}, 10), WorkerPool::Admission::kOverloaded);
  // ...but not for b, whose queue is its own, nor without a limit.
  EXPECT_EQ(pool.Submit("b", [] {}, 10), WorkerPool::Admission::kQueued);
  EXPECT_EQ(pool.Submit("c", [] {}), WorkerPool::Admission::kQueued);
  EXPECT_EQ(pool.Queued(), 3);
  busy.Release();
  pool.Shutdown();
  EXPECT_EQ(pool.Submit("c", [] {}), WorkerPool::Admission::kStopped);
}

TEST(WorkerPool, OverloadRefusesAKeyTwiceInARowUnderTwiceTheLimitFourTimesPastIt) {
  WorkerPool pool(1, 100);
  ASSERT_EQ(pool.Submit("warm", [] { std::this_thread::sleep_for(std::chrono::milliseconds(20)); }, 1000),
            WorkerPool::Admission::kQueued);
  BusyWorker busy(pool, "block");  // "warm" ran: the mean task time is now about 20 ms
  const double mean = pool.MeanTaskMs();
  ASSERT_GE(mean, 20.0);
  ASSERT_EQ(pool.Submit("b", [] {}, 1), WorkerPool::Admission::kQueued);  // nothing ahead
  // One task ahead (~mean ms). With a limit just under it, c is refused
  // twice, then admitted: the estimate is under twice the limit.
  const double limit = 0.9 * mean;
  EXPECT_EQ(pool.Submit("c", [] {}, limit), WorkerPool::Admission::kOverloaded);
  EXPECT_EQ(pool.Submit("c", [] {}, limit), WorkerPool::Admission::kOverloaded);
  EXPECT_EQ(pool.Submit("c", [] {}, limit), WorkerPool::Admission::kQueued);
  // Admitted, its count starts again (b's and c's tasks are ahead of d).
  EXPECT_EQ(pool.Submit("d", [] {}, 1.2 * mean), WorkerPool::Admission::kOverloaded);
  EXPECT_EQ(pool.Submit("d", [] {}, 1.2 * mean), WorkerPool::Admission::kOverloaded);
  EXPECT_EQ(pool.Submit("d", [] {}, 1.2 * mean), WorkerPool::Admission::kQueued);
  // Past twice the limit a starving key is refused four times in a row, then
  // admitted: a gap of five frames is the most a robot's track has to bridge.
  for (int i = 0; i < WorkerPool::kMaxRefusedInARow; ++i) {
    EXPECT_EQ(pool.Submit("e", [] {}, 0.3 * mean), WorkerPool::Admission::kOverloaded) << "attempt " << i;
  }
  EXPECT_EQ(pool.Submit("e", [] {}, 0.3 * mean), WorkerPool::Admission::kQueued);
  EXPECT_EQ(pool.Submit("e2", [] {}, 0.3 * mean), WorkerPool::Admission::kOverloaded);  // others still are
  EXPECT_EQ(pool.Queued(), 4);
  busy.Release();
  pool.Shutdown();
}

}  // namespace
}  // namespace ulysse::server
