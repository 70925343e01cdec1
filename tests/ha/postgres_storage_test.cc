// PostgresStorage on a real PostgreSQL (initdb in a temporary directory):
// the schema and its version, the same contract as the SQLite store, the
// leases and the fencing of frame commits, and the store going away.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>

#include "server/postgres_storage.h"
#include "tests/support/ha_cluster.h"

namespace ulysse::server {
namespace {

using ulysse::testing::PostgresProcess;

PostgresOptions Options(const std::string& replica, int lease_ms = 2000, int history = 64) {
  PostgresOptions o;
  o.replica_id = replica;
  o.lease = std::chrono::milliseconds(lease_ms);
  o.history_size = history;
  o.connect_timeout = std::chrono::seconds(5);
  return o;
}

StoreError CommitAndWait(Storage& store, FrameCommit commit) {
  std::mutex m;
  std::condition_variable cv;
  std::optional<StoreError> outcome;
  store.CommitFrameAsync(std::move(commit), [&](const StoreError& e) {
    std::lock_guard lock(m);
    outcome = e;
    cv.notify_one();
  });
  std::unique_lock lock(m);
  cv.wait(lock, [&] { return outcome.has_value(); });
  return *outcome;
}

class PostgresStorageTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(pg_.Start()); }
  PostgresProcess pg_;
};

TEST_F(PostgresStorageTest, CreatesTheSchemaOnceAndRecordsItsVersion) {
  {
    PostgresStorage store(pg_.uri(), Options("a"));
    EXPECT_EQ(store.SchemaVersion(), PostgresStorage::kSchemaVersion);
  }
  PostgresStorage again(pg_.uri(), Options("b"));  // finds it migrated
  EXPECT_EQ(again.SchemaVersion(), PostgresStorage::kSchemaVersion);
  EXPECT_TRUE(again.Shared());
}

TEST_F(PostgresStorageTest, ModelsSessionsAndPagesLikeTheSqliteStore) {
  PostgresStorage store(pg_.uri(), Options("a"));
  EXPECT_FALSE(store.CreateSession({"x", "m1", -1, "r"}));  // no model m1 yet
  EXPECT_TRUE(store.PutModel({"m1", "airlock", "cao", std::string("fi\0les", 6), "summary", 5}));
  EXPECT_FALSE(store.PutModel({"m1", "other", "cao", "x", "y", 1}));
  auto m = store.GetModel("m1");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->files_blob, std::string("fi\0les", 6));  // bytes, not text
  EXPECT_EQ(m->size_bytes, 5);
  for (const char* id : {"c", "a", "e", "b", "d", "B-1"}) EXPECT_TRUE(store.CreateSession({id, "m1", -1, "r0"}));
  EXPECT_FALSE(store.CreateSession({"a", "m1", -1, "r0"}));
  EXPECT_EQ(store.CountSessions(), 6);
  // Byte order, as SQLite pages them: "B-1" before the lower-case ids.
  auto page = store.ListSessions("", 3);
  ASSERT_EQ(page.size(), 3u);
  EXPECT_EQ(page[0].session_id, "B-1");
  EXPECT_EQ(page[1].session_id, "a");
  EXPECT_EQ(store.ListSessions("d", 10).size(), 1u);
  EXPECT_TRUE(store.UpdateSession({"a", "m1", 7, "r7"}));
  EXPECT_EQ(store.GetSession("a")->last_sequence, 7);
  EXPECT_TRUE(store.DeleteSession("c"));
  EXPECT_FALSE(store.DeleteSession("c"));
  EXPECT_FALSE(store.GetSession("c"));
}

TEST_F(PostgresStorageTest, LeasesFenceEveryCommitByEpochAndLastSequence) {
  PostgresStorage a(pg_.uri(), Options("replica-a", 300, 3));
  PostgresStorage b(pg_.uri(), Options("replica-b", 300, 3));
  ASSERT_TRUE(a.PutModel({"m1", "n", "cao", "f", "s", 1}));
  ASSERT_TRUE(a.CreateSession({"s", "m1", -1, "r"}));

  const LeaseStore::Grant ga = a.AcquireLease("s", false);
  ASSERT_TRUE(ga.granted);
  const LeaseStore::Grant refused = b.AcquireLease("s", false);
  EXPECT_TRUE(refused.exists);
  EXPECT_FALSE(refused.granted);
  EXPECT_EQ(refused.holder, "replica-a");
  EXPECT_FALSE(b.AcquireLease("nope", false).exists);

  EXPECT_TRUE(CommitAndWait(a, {"s", 0, "result-a0", "record-a0", ga.epoch, -1}).empty());
  // On top of a state the store does not have: refused.
  EXPECT_EQ(CommitAndWait(a, {"s", 1, "x", "x", ga.epoch, 5}).kind, StoreFailure::kFenced);

  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // a's lease runs out
  const LeaseStore::Grant gb = b.AcquireLease("s", false);
  ASSERT_TRUE(gb.granted);
  EXPECT_GT(gb.epoch, ga.epoch);
  // The old owner, whatever it believes, can no longer write.
  const StoreError fenced = CommitAndWait(a, {"s", 1, "result-a1", "record-a1", ga.epoch, 0});
  EXPECT_EQ(fenced.kind, StoreFailure::kFenced);
  EXPECT_NE(fenced.message.find("'replica-b'"), std::string::npos) << fenced.message;
  EXPECT_TRUE(a.RenewLeases({{"s", ga.epoch}}) == std::vector<std::string>{"s"});
  for (int64_t k = 1; k <= 4; ++k) {
    EXPECT_TRUE(CommitAndWait(b, {"s", k, "result-b" + std::to_string(k), "record", gb.epoch, k - 1}).empty());
  }
  EXPECT_TRUE(b.RenewLeases({{"s", gb.epoch}}).empty());
  // One chain, the history bounded to the last 3.
  EXPECT_EQ(b.GetSession("s")->last_sequence, 4);
  const auto recent = b.RecentResults("s", 10);
  ASSERT_EQ(recent.size(), 3u);
  EXPECT_EQ(recent[0], (std::pair<int64_t, std::string>{4, "result-b4"}));
  EXPECT_EQ(recent[2].first, 2);
  EXPECT_FALSE(b.GetResult("s", 0));

  // A forced take (an operator's reset elsewhere) fences the live owner too;
  // a released lease is free at once.
  const LeaseStore::Grant forced = a.AcquireLease("s", true);
  ASSERT_TRUE(forced.granted);
  EXPECT_EQ(CommitAndWait(b, {"s", 5, "x", "x", gb.epoch, 4}).kind, StoreFailure::kFenced);
  a.ReleaseLeases({});
  EXPECT_TRUE(b.AcquireLease("s", false).granted);
  EXPECT_TRUE(b.DeleteSession("s"));
  EXPECT_EQ(CommitAndWait(b, {"s", 5, "x", "x", gb.epoch, 4}).kind, StoreFailure::kGone);
}

TEST_F(PostgresStorageTest, StoreLossIsUnavailableAndTheStoreReconnectsByItself) {
  PostgresStorage store(pg_.uri(), Options("a"));
  ASSERT_TRUE(store.PutModel({"m1", "n", "cao", "f", "s", 1}));
  ASSERT_TRUE(store.CreateSession({"s", "m1", -1, "r"}));
  const LeaseStore::Grant g = store.AcquireLease("s", false);
  ASSERT_TRUE(CommitAndWait(store, {"s", 0, "r0", "rec0", g.epoch, -1}).empty());

  pg_.Stop();
  EXPECT_EQ(CommitAndWait(store, {"s", 1, "r1", "rec1", g.epoch, 0}).kind, StoreFailure::kUnavailable);
  EXPECT_THROW(store.GetSession("s"), StoreUnavailable);
  std::string why;
  EXPECT_FALSE(store.Reachable(&why));
  EXPECT_NE(why.find("unreachable"), std::string::npos) << why;

  ASSERT_TRUE(pg_.Start());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  bool back = false;
  while (!back && std::chrono::steady_clock::now() < deadline) {
    try {
      store.Probe();
      back = true;
    } catch (const StoreUnavailable&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ASSERT_TRUE(back);
  EXPECT_TRUE(store.Reachable(nullptr));
  EXPECT_EQ(store.GetSession("s")->last_sequence, 0);  // nothing acknowledged lost, nothing half-written
  EXPECT_TRUE(CommitAndWait(store, {"s", 1, "r1", "rec1", g.epoch, 0}).empty());
  EXPECT_EQ(store.GetResult("s", 1), "r1");
}

TEST(PostgresStoreUri, AMalformedUriIsOneClearErrorAndTheServerExitsTwo) {
  EXPECT_THROW(ParsePgUri("mysql://u@h/db"), Error);
  try {
    ParsePgUri("postgresql://u@h:5432/db?nosuchoption=1");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--store: cannot parse the PostgreSQL URI"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParsePgUri("postgresql://u@h:notaport/db"), Error);
  EXPECT_EQ(ParsePgUri("postgresql://ulysse:secret@db:5432/fleet").display, "postgresql://ulysse@db:5432/fleet");
  const std::string cmd = ulysse::testing::ServerBinary() + " --store 'postgres//nope' 2>&1";
  FILE* out = ::popen(cmd.c_str(), "r");
  ASSERT_TRUE(out);
  std::string text;
  char buffer[512];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, out)) > 0;) text.append(buffer, n);
  const int status = ::pclose(out);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(text.find("--store: 'postgres//nope' is not a PostgreSQL URI"), std::string::npos) << text;
}

}  // namespace
}  // namespace ulysse::server
