// WorkerPool: per-key order, parallelism across keys, bounded queue, the
// wait for a worker that load shedding reads.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "server/worker_pool.h"

namespace ulysse::server {
namespace {

TEST(WorkerPool, TasksOfOneKeyRunInOrderOneAtATime) {
  WorkerPool pool(4, 1000);
  std::mutex mutex;
  std::vector<int> order;
  std::atomic<int> running{0};
  std::atomic<bool> overlap{false};
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(pool.Submit("session", [&, i] {
      if (running.fetch_add(1) != 0) overlap = true;
      {
        std::lock_guard lock(mutex);
        order.push_back(i);
      }
      running.fetch_sub(1);
    }));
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
    ASSERT_TRUE(pool.Submit(key, [&] {
      arrived.fetch_add(1);
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (arrived.load() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
      if (arrived.load() == 2) both = true;
    }));
  }
  pool.Shutdown();
  EXPECT_TRUE(both);  // each waited for the other: they ran at the same time
}

TEST(WorkerPool, FullQueueRefusesInsteadOfGrowing) {
  WorkerPool pool(1, 3);
  std::atomic<bool> release{false};
  std::atomic<bool> started{false};
  ASSERT_TRUE(pool.Submit("a", [&] {
    started = true;
    while (!release) std::this_thread::yield();
  }));
  while (!started) std::this_thread::yield();  // the worker is busy; the queue is empty
  EXPECT_TRUE(pool.Submit("a", [] {}));
  EXPECT_TRUE(pool.Submit("b", [] {}));
  EXPECT_TRUE(pool.Submit("", [] {}));
  EXPECT_EQ(pool.Queued(), 3);
  EXPECT_FALSE(pool.Submit("c", [] {}));  // full
  release = true;
  pool.Shutdown();
  EXPECT_EQ(pool.Queued(), 0);
  EXPECT_FALSE(pool.Submit("a", [] {}));  // shut down
}

// The wait a task is told about is the pool's backlog: a task stuck behind
// its own key's earlier task while a worker is free waited for nothing; a
// task of another key with no free worker waited for the busy one.
TEST(WorkerPool, WaitForWorkerCountsTheBacklogNotTheKeysOwnTasks) {
  using namespace std::chrono_literals;
  const auto hold = 300ms;
  {
    WorkerPool pool(2, 10);  // a worker stays free throughout
    std::atomic<bool> first_started{false};
    std::atomic<double> second_waited_ms{-1};
    ASSERT_TRUE(pool.Submit("a", [&] {
      first_started = true;
      std::this_thread::sleep_for(hold);
    }));
    while (!first_started) std::this_thread::yield();
    ASSERT_TRUE(pool.Submit("a", WorkerPool::TimedTask([&](WorkerPool::Clock::duration waited) {
      second_waited_ms = std::chrono::duration<double, std::milli>(waited).count();
    })));
    pool.Shutdown();
    // It ran about 300 ms after its submission, but was next in line for
    // only the moment between its predecessor's end and its start.
    EXPECT_GE(second_waited_ms.load(), 0.0);
    EXPECT_LT(second_waited_ms.load(), 150.0);
  }
  {
    WorkerPool pool(1, 10);  // the only worker is busy
    std::atomic<bool> first_started{false};
    std::atomic<double> other_waited_ms{-1};
    ASSERT_TRUE(pool.Submit("a", [&] {
      first_started = true;
      std::this_thread::sleep_for(hold);
    }));
    while (!first_started) std::this_thread::yield();
    ASSERT_TRUE(pool.Submit("b", WorkerPool::TimedTask([&](WorkerPool::Clock::duration waited) {
      other_waited_ms = std::chrono::duration<double, std::milli>(waited).count();
    })));
    pool.Shutdown();
    EXPECT_GE(other_waited_ms.load(), 200.0);
  }
}

}  // namespace
}  // namespace ulysse::server
