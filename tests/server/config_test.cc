// ulysse-server configuration: defaults, YAML file, flags over the file, errors.
#include <gtest/gtest.h>

#include <fstream>

#include "core/base/error.h"
#include "server/config.h"
#include "tests/server/server_process.h"

namespace ulysse::server {
namespace {

using ulysse::testing::TempDir;

bool Parse(std::vector<std::string> args, ServerConfig* c, int* code) {
  args.insert(args.begin(), "ulysse-server");
  std::vector<const char*> argv;
  for (auto& a : args) argv.push_back(a.c_str());
  return ParseServerConfig(static_cast<int>(argv.size()), argv.data(), c, code);
}

TEST(ServerConfig, Defaults) {
  ServerConfig c;
  int code = -1;
  ASSERT_TRUE(Parse({}, &c, &code));
  EXPECT_EQ(c.listen_address, "127.0.0.1:50051");
  EXPECT_EQ(c.max_message_bytes, 16 << 20);
  EXPECT_EQ(c.worker_threads, 0);
  EXPECT_GE(c.EffectiveWorkers(), 1);
  EXPECT_TRUE(c.tokens_file.empty());
  EXPECT_EQ(c.max_queue_wait_ms, 50);
}

TEST(ServerConfig, FlagsOverrideTheFile) {
  TempDir dir;
  const auto file = dir.path() / "server.yaml";
  std::ofstream(file) << "listen_address: 127.0.0.1:6000\nworker_threads: 3\nmax_sessions: 7\nsync_full: false\n"
                          "max_queue_wait_ms: 80\n";
  ServerConfig c;
  int code = -1;
  ASSERT_TRUE(Parse({"--config", file.string(), "--worker-threads", "5"}, &c, &code));
  EXPECT_EQ(c.listen_address, "127.0.0.1:6000");
  EXPECT_EQ(c.worker_threads, 5);
  EXPECT_EQ(c.max_sessions, 7);
  EXPECT_FALSE(c.sync_full);
  EXPECT_EQ(c.max_queue_wait_ms, 80);
}

TEST(ServerConfig, ErrorsNameTheKeyOrFlag) {
  TempDir dir;
  const auto file = dir.path() / "server.yaml";
  std::ofstream(file) << "listen_address: 127.0.0.1:6000\nworkers: 3\n";
  ServerConfig c;
  int code = -1;
  try {
    Parse({"--config", file.string()}, &c, &code);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("server.yaml:2: unknown key 'workers'"), std::string::npos) << e.what();
  }
  std::ofstream(file, std::ios::trunc) << "max_queued_tasks: -1\n";
  EXPECT_THROW(Parse({"--config", file.string()}, &c, &code), Error);
  try {
    Parse({"--tls-cert", "a.pem"}, &c, &code);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--tls-cert and --tls-key"), std::string::npos);
  }
  try {
    Parse({"--max-queue-wait-ms", "0"}, &c, &code);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--max-queue-wait-ms: must be > 0"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(Parse({"--no-such-flag"}, &c, &code));
  EXPECT_NE(code, 0);
}

}  // namespace
}  // namespace ulysse::server

namespace ulysse::server {
namespace {

TEST(ServerConfig, SharedStoreFlagsAndKeys) {
  ServerConfig c;
  int code = -1;
  ASSERT_TRUE(Parse({}, &c, &code));
  EXPECT_TRUE(c.store.empty());  // SQLite in --data-dir, as before
  EXPECT_EQ(c.lease_ms, 2000);
  EXPECT_EQ(c.lease_renew_ms, 500);
  TempDir dir;
  const auto file = dir.path() / "replica.yaml";
  std::ofstream(file) << "store: postgresql://ulysse@db:5432/fleet\nreplica_id: r7\nlease_ms: 3000\n";
  ASSERT_TRUE(Parse({"--config", file.string(), "--lease-renew-ms", "1000"}, &c, &code));
  EXPECT_EQ(c.store, "postgresql://ulysse@db:5432/fleet");
  EXPECT_EQ(c.replica_id, "r7");
  EXPECT_EQ(c.lease_ms, 3000);
  EXPECT_EQ(c.lease_renew_ms, 1000);
  auto error = [&](std::vector<std::string> args) {
    try {
      ServerConfig ignored;
      Parse(std::move(args), &ignored, &code);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error({"--lease-ms", "2000", "--lease-renew-ms", "1500"}),
            "--lease-renew-ms: must be >= 10 and at most half of --lease-ms (2000), got 1500");
  EXPECT_NE(error({"--store", "sqlite:///x.db"}).find("--store: 'sqlite:///x.db' is not a PostgreSQL URI"),
            std::string::npos);
  EXPECT_NE(error({"--store", "postgresql://u:secret@h:port/db"}).find("--store: the port"), std::string::npos);
}

}  // namespace
}  // namespace ulysse::server
