// `ulysse replay`, the load test, against the real server on loopback: its
// JSON report counts every frame, keeps the robots apart and scores them
// against ground truth; overloaded, the server sheds frames but never more
// than WorkerPool::kMaxRefusedInARow of one robot in a row.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <set>
#include <sys/wait.h>

#include "server/worker_pool.h"
#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

struct ReplayRun {
  int exit_code = -1;
  nlohmann::json report;
};

ReplayRun RunReplay(const ServerProcess& server, const std::string& args) {
  const std::string cmd = std::string(ULYSSE_BINARY_DIR) + "/client/ulysse replay --server " + server.address() +
                          " --sequence " + AirlockRun().directory.string() + " --json " + args + " 2>/dev/null";
  ReplayRun run;
  FILE* out = ::popen(cmd.c_str(), "r");
  if (!out) return run;
  std::string text;
  char buffer[4096];
  for (size_t n; (n = std::fread(buffer, 1, sizeof(buffer), out)) > 0;) text.append(buffer, n);
  const int status = ::pclose(out);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.report = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  return run;
}

TEST(CliReplay, ReportsEveryFrameAndEveryRobotApart) {
  TempDir dir;
  ServerProcess server(dir.path() / "data");
  ASSERT_TRUE(server.Start());
  const ReplayRun run = RunReplay(server, "--robots 3 --rate 10 --duration 2");
  ASSERT_FALSE(run.report.is_discarded()) << "no JSON report; server log: " << server.Log();
  const nlohmann::json& r = run.report;
  EXPECT_EQ(run.exit_code, 0) << r.dump(2);
  EXPECT_EQ(r["robots"], 3);
  EXPECT_GT(r["frames_sent"].get<int64_t>(), 30);  // 3 robots x 10 Hz x 2 s, less the stagger
  EXPECT_EQ(r["frames_answered"], r["frames_sent"]);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"].dump();
  EXPECT_EQ(r["longest_refused_run"], 0);
  EXPECT_EQ(r["skipped_by_client"], 0);
  // Each robot at a random phase of its period, seeded.
  EXPECT_EQ(r["starts"]["seed"], 1);
  EXPECT_DOUBLE_EQ(r["starts"]["period_ms"].get<double>(), 100.0);
  EXPECT_GE(r["starts"]["first_start_ms"].get<double>(), 0.0);
  EXPECT_LT(r["starts"]["last_start_ms"].get<double>(), 100.0);
  EXPECT_LE(r["starts"]["most_in_a_tenth_of_the_period"].get<int>(), 3);
  EXPECT_GT(r["latency_ms"]["p50"].get<double>(), 0.0);
  EXPECT_LE(r["latency_ms"]["p50"].get<double>(), r["latency_ms"]["p99"].get<double>());
  EXPECT_FALSE(r["timeline"].empty());
  ASSERT_EQ(r["per_robot"].size(), 3u);
  std::set<std::string> sessions;
  int64_t sent = 0;
  for (const nlohmann::json& robot : r["per_robot"]) {
    sessions.insert(robot["session"].get<std::string>());
    sent += robot["sent"].get<int64_t>();
    EXPECT_EQ(robot["answered"], robot["sent"]);
    EXPECT_EQ(robot["lost"], 0) << robot.dump();
    // Scored against ground truth: results of another robot's run would be far off.
    EXPECT_EQ(robot["scored"], robot["answered"]);
    EXPECT_LT(robot["mean_translation_error_m"].get<double>(), 0.03) << robot.dump();
  }
  EXPECT_EQ(sessions.size(), 3u);
  EXPECT_EQ(sent, r["frames_sent"].get<int64_t>());
  EXPECT_EQ(server.Stop(), 0);
}

TEST(CliReplay, TheSeedDecidesTheRobotsPhases) {
  TempDir dir;
  ServerProcess server(dir.path() / "data");
  ASSERT_TRUE(server.Start());
  const ReplayRun a = RunReplay(server, "--robots 4 --rate 10 --duration 1 --seed 7 --ramp-up 0.5");
  const ReplayRun b = RunReplay(server, "--robots 4 --rate 10 --duration 1 --seed 7 --ramp-up 0.5");
  const ReplayRun c = RunReplay(server, "--robots 4 --rate 10 --duration 1 --seed 8 --ramp-up 0.5");
  for (const ReplayRun* run : {&a, &b, &c}) ASSERT_FALSE(run->report.is_discarded()) << server.Log();
  EXPECT_EQ(a.report["starts"], b.report["starts"]);
  EXPECT_NE(a.report["starts"]["phase_min_gap_ms"], c.report["starts"]["phase_min_gap_ms"]);
  EXPECT_EQ(c.report["starts"]["seed"], 8);
  // Over a 0.5 s ramp-up: whole periods, plus a phase within one.
  EXPECT_LT(a.report["starts"]["last_start_ms"].get<double>(), 500.0);
  EXPECT_GE(a.report["starts"]["last_start_ms"].get<double>(), 300.0);  // robot 3 starts after 3 periods
  EXPECT_EQ(server.Stop(), 0);
}

TEST(CliReplay, OverloadShedsFramesButNeverALongRunOfOneRobot) {
  TempDir dir;
  // One worker and a 1 ms wait limit: 12 robots at 30 Hz are far more than it takes.
  ServerProcess server(dir.path() / "data", {"--worker-threads", "1", "--max-queue-wait-ms", "1"});
  ASSERT_TRUE(server.Start());
  const ReplayRun run = RunReplay(server, "--robots 12 --rate 30 --duration 3");
  ASSERT_FALSE(run.report.is_discarded()) << "no JSON report; server log: " << server.Log();
  const nlohmann::json& r = run.report;
  EXPECT_NE(run.exit_code, 0);  // refusals make the load test fail
  EXPECT_EQ(r["frames_answered"], r["frames_sent"]);  // refused frames are answered too
  ASSERT_TRUE(r["errors"].contains("RESOURCE_EXHAUSTED")) << r["errors"].dump();
  EXPECT_GT(r["errors"]["RESOURCE_EXHAUSTED"].get<int64_t>(), 0);
  EXPECT_EQ(r["errors"].size(), 1u) << r["errors"].dump();
  EXPECT_GE(r["longest_refused_run"].get<int64_t>(), 1);
  EXPECT_LE(r["longest_refused_run"].get<int64_t>(), server::WorkerPool::kMaxRefusedInARow);
  // Frames the streams skipped (never sent) are unprocessed too.
  EXPECT_GE(r["longest_unprocessed_run"].get<int64_t>(), r["longest_refused_run"].get<int64_t>());
  EXPECT_GE(r["skipped_by_client"].get<int64_t>(), 0);
  for (const nlohmann::json& robot : r["per_robot"]) {
    EXPECT_LE(robot["longest_refused_run"].get<int64_t>(), server::WorkerPool::kMaxRefusedInARow) << robot.dump();
    EXPECT_GT(robot["ok"].get<int64_t>() + robot["degraded"].get<int64_t>(), 0) << robot.dump();
  }
  EXPECT_EQ(server.Stop(), 0);
}

}  // namespace
}  // namespace ulysse::testing
