// SqliteStorage on a real database file: models, sessions, paging, frame
// commits (group commit, history bound, barriers) and reopening.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "core/base/error.h"
#include "server/sqlite_storage.h"
#include "tests/server/server_process.h"

namespace ulysse::server {
namespace {

using ulysse::testing::TempDir;

SessionRow Row(const std::string& id, const std::string& record = "r0") { return {id, "m1", -1, record}; }
// "s<i>" (built without operator+ on a temporary: GCC 12 warns falsely there).
std::string Sid(int i) {
  std::string s = "s";
  s += std::to_string(i);
  return s;
}

TEST(SqliteStorage, ModelsAreKeyedById) {
  TempDir dir;
  SqliteStorage store(dir.path() / "db.sqlite");
  EXPECT_TRUE(store.PutModel({"m1", "airlock", "cao", "files", "summary", 5}));
  EXPECT_FALSE(store.PutModel({"m1", "other", "cao", "x", "y", 1}));  // same id: nothing changes
  auto m = store.GetModel("m1");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->name, "airlock");
  EXPECT_EQ(m->files_blob, "files");
  EXPECT_EQ(m->size_bytes, 5);
  EXPECT_FALSE(store.GetModel("m2"));
}

TEST(SqliteStorage, SessionsCreateGetListDelete) {
  TempDir dir;
  SqliteStorage store(dir.path() / "db.sqlite");
  ASSERT_TRUE(store.PutModel({"m1", "a", "cao", "", "", 0}));
  for (const char* id : {"c", "a", "e", "b", "d"}) EXPECT_TRUE(store.CreateSession(Row(id)));
  EXPECT_FALSE(store.CreateSession(Row("a")));
  EXPECT_EQ(store.CountSessions(), 5);
  // Pages in id order.
  auto page1 = store.ListSessions("", 2);
  ASSERT_EQ(page1.size(), 2u);
  EXPECT_EQ(page1[0].session_id, "a");
  EXPECT_EQ(page1[1].session_id, "b");
  auto page2 = store.ListSessions("b", 2);
  ASSERT_EQ(page2.size(), 2u);
  EXPECT_EQ(page2[0].session_id, "c");
  auto page3 = store.ListSessions("d", 2);
  ASSERT_EQ(page3.size(), 1u);
  EXPECT_EQ(page3[0].session_id, "e");
  EXPECT_TRUE(store.DeleteSession("c"));
  EXPECT_FALSE(store.DeleteSession("c"));
  EXPECT_FALSE(store.GetSession("c"));
  EXPECT_EQ(store.CountSessions(), 4);
}

TEST(SqliteStorage, SessionNeedsAnExistingModel) {
  TempDir dir;
  SqliteStorage store(dir.path() / "db.sqlite");
  EXPECT_FALSE(store.CreateSession(Row("a")));  // foreign key: no model m1
}

TEST(SqliteStorage, FrameCommitsAreDurableAndHistoryIsBounded) {
  TempDir dir;
  const auto file = dir.path() / "db.sqlite";
  {
    SqliteOptions options;
    options.history_size = 3;
    SqliteStorage store(file, options);
    ASSERT_TRUE(store.PutModel({"m1", "a", "cao", "", "", 0}));
    ASSERT_TRUE(store.CreateSession(Row("s")));
    for (int seq : {0, 1, 2, 5, 6}) {
      store.CommitFrame({"s", seq, "result" + std::to_string(seq), "record" + std::to_string(seq)});
    }
    auto row = store.GetSession("s");
    ASSERT_TRUE(row);
    EXPECT_EQ(row->last_sequence, 6);
    EXPECT_EQ(row->record_blob, "record6");
    EXPECT_FALSE(store.GetResult("s", 1));  // trimmed: only the 3 newest are kept
    EXPECT_EQ(store.GetResult("s", 2).value_or(""), "result2");
    auto recent = store.RecentResults("s", 10);
    ASSERT_EQ(recent.size(), 3u);
    EXPECT_EQ(recent[0].first, 6);
    EXPECT_EQ(recent[2].first, 2);
  }
  // Reopened: everything committed is there.
  SqliteStorage reopened(file);
  auto row = reopened.GetSession("s");
  ASSERT_TRUE(row);
  EXPECT_EQ(row->last_sequence, 6);
  EXPECT_EQ(reopened.GetResult("s", 6).value_or(""), "result6");
}

TEST(SqliteStorage, CommitToADeletedSessionKeepsNothing) {
  TempDir dir;
  SqliteStorage store(dir.path() / "db.sqlite");
  ASSERT_TRUE(store.PutModel({"m1", "a", "cao", "", "", 0}));
  ASSERT_TRUE(store.CreateSession(Row("s")));
  ASSERT_TRUE(store.DeleteSession("s"));
  store.CommitFrame({"s", 0, "r", "rec"});
  EXPECT_FALSE(store.GetSession("s"));
  EXPECT_FALSE(store.GetResult("s", 0));
}

TEST(SqliteStorage, ConcurrentCommitsShareTransactions) {
  TempDir dir;
  SqliteStorage store(dir.path() / "db.sqlite");
  ASSERT_TRUE(store.PutModel({"m1", "a", "cao", "", "", 0}));
  constexpr int kSessions = 8, kFrames = 25;
  for (int i = 0; i < kSessions; ++i) ASSERT_TRUE(store.CreateSession(Row(Sid(i))));
  std::atomic<int> done{0};
  // Asynchronous commits from several threads; callbacks in call order per thread.
  std::vector<std::thread> threads;
  std::atomic<bool> order_ok{true};
  for (int i = 0; i < kSessions; ++i) {
    threads.emplace_back([&, i] {
      std::atomic<int> last{-1};
      for (int f = 0; f < kFrames; ++f) {
        store.CommitFrameAsync({Sid(i), f, "r", "rec"}, [&, f](const std::string& error) {
          if (!error.empty() || last.exchange(f) != f - 1) order_ok = false;
          ++done;
        });
      }
      // A barrier answers after every earlier commit of this thread.
      store.CommitFrame({});
      if (last.load() != kFrames - 1) order_ok = false;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_TRUE(order_ok);
  EXPECT_EQ(done.load(), kSessions * kFrames);
  const StorageStats stats = store.Stats();
  EXPECT_EQ(stats.commits, kSessions * kFrames);
  EXPECT_LT(stats.transactions, stats.commits);  // grouped
  for (int i = 0; i < kSessions; ++i) EXPECT_EQ(store.GetSession(Sid(i))->last_sequence, kFrames - 1);
}

TEST(SqliteStorage, UnopenableFileNamesIt) {
  try {
    SqliteStorage store("/nonexistent-dir/for/sure/db.sqlite");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/for/sure/db.sqlite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ulysse::server
