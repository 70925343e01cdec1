// WorkerPool: per-key order, parallelism across keys, bounded queue.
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

}  // namespace
}  // namespace ulysse::server
