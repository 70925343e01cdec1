// bench_ha: the multi-replica deployment on this machine, with the `ha`
// tests' real processes (PostgreSQL, replicas, HAProxy with deploy/haproxy).
//
//   bench_ha --mode throughput --replicas N --store sqlite|postgresql --robots R --duration S [--direct]
//     `ulysse replay --raw --json` through the proxy (or, --direct, to replica 1 itself); prints
//     replay's report plus the store's CPU per committed frame: SQLite's committer thread, or every
//     PostgreSQL process plus the replicas' committer threads.
//   bench_ha --mode failover --kills K --robots R
//     R robots through the proxy; K times, SIGKILL the replica serving robot k and measure, for each
//     of its robots, the time from the kill to its first answer (necessarily from another replica);
//     then every acknowledged answer is compared with the store.
// Both print one JSON object on stdout. bench/replay --ha runs them and prints the table.
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>

#include <nlohmann/json.hpp>

#include "tests/support/ha_cluster.h"
#include "tests/support/ha_fleet.h"

namespace ulysse::testing {
namespace {

// CPU seconds of the threads of `pid` named `name` (from /proc).
double ThreadCpuSeconds(int pid, const std::string& name) {
  const long ticks = sysconf(_SC_CLK_TCK);
  double total = 0;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator(tasks, ec)) {
    std::string comm = ReadText(task.path() / "comm");
    while (!comm.empty() && comm.back() == '\n') comm.pop_back();
    if (comm != name) continue;
    const std::string stat = ReadText(task.path() / "stat");
    std::istringstream rest(stat.substr(stat.rfind(')') + 2));
    std::vector<std::string> f;
    for (std::string x; rest >> x;) f.push_back(x);
    if (f.size() > 12) total += (std::stod(f[11]) + std::stod(f[12])) / ticks;
  }
  return total;
}

std::string Flag(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (argv[i] == "--" + name) return argv[i + 1];
  }
  return fallback;
}
bool Has(int argc, char** argv, const std::string& name) {
  for (int i = 1; i < argc; ++i) {
    if (argv[i] == "--" + name) return true;
  }
  return false;
}

nlohmann::json RunReplay(const std::string& target, int robots, int duration) {
  const std::string cmd = std::string(ULYSSE_BINARY_DIR) + "/client/ulysse replay --server " + target +
                          " --sequence " + AirlockRun().directory.string() + " --robots " + std::to_string(robots) +
                          " --rate 10 --duration " + std::to_string(duration) + " --ramp-up 2 --raw --json 2>/dev/null";
  FILE* out = ::popen(cmd.c_str(), "r");
  std::string text;
  char buffer[4096];
  for (size_t n; out && (n = std::fread(buffer, 1, sizeof buffer, out)) > 0;) text.append(buffer, n);
  if (out) ::pclose(out);
  return nlohmann::json::parse(text, nullptr, false);
}

int Throughput(int argc, char** argv) {
  const int replicas = std::stoi(Flag(argc, argv, "replicas", "1"));
  const std::string store = Flag(argc, argv, "store", "postgresql");
  const int robots = std::stoi(Flag(argc, argv, "robots", "32"));
  const int duration = std::stoi(Flag(argc, argv, "duration", "30"));
  const bool direct = Has(argc, argv, "direct");
  AirlockRun();
  nlohmann::json out = {{"replicas", replicas}, {"store", store}, {"robots", robots}, {"direct", direct}};
  std::unique_ptr<HaCluster> cluster;
  std::unique_ptr<TempDir> dir;
  std::unique_ptr<ServerProcess> sqlite;
  std::unique_ptr<HaProxyProcess> proxy;
  std::string target;
  if (store == "sqlite") {
    dir = std::make_unique<TempDir>();
    sqlite = std::make_unique<ServerProcess>(dir->path() / "data", std::vector<std::string>{"--max-queue-wait-ms", "50"});
    if (!sqlite->Start()) return 1;
    proxy = std::make_unique<HaProxyProcess>(dir->path() / "haproxy.log", std::vector<std::string>{sqlite->address()});
    if (!proxy->Start()) return 1;
    target = direct ? sqlite->address() : proxy->address();
  } else {
    cluster = std::make_unique<HaCluster>(replicas, std::vector<std::string>{"--max-queue-wait-ms", "50"});
    if (auto s = cluster->Start(); !s) {
      std::fprintf(stderr, "%s\n", s.message());
      return 1;
    }
    target = direct ? cluster->replica(0).address() : cluster->proxy().address();
  }
  auto store_cpu = [&] {
    if (sqlite) return ThreadCpuSeconds(sqlite->pid(), "ulysse-commit");
    double s = cluster->postgres().CpuSeconds();
    for (int i = 0; i < cluster->replicas(); ++i) s += ThreadCpuSeconds(cluster->replica(i).pid(), "ulysse-commit");
    return s;
  };
  const double before = store_cpu();
  const nlohmann::json report = RunReplay(target, robots, duration);
  const double after = store_cpu();
  if (report.is_discarded()) return 1;
  const int64_t frames = report["server_ms"]["frames"].get<int64_t>();
  out["report"] = report;
  out["store_cpu_s"] = after - before;
  out["store_cpu_ms_per_frame"] = frames ? (after - before) * 1000.0 / frames : 0.0;
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

int Failover(int argc, char** argv) {
  const int kills = std::stoi(Flag(argc, argv, "kills", "20"));
  const int n = std::stoi(Flag(argc, argv, "robots", "8"));
  HaCluster cluster(3, {"--history-size", "1000000"});
  if (auto s = cluster.Start(); !s) {
    std::fprintf(stderr, "%s\n", s.message());
    return 1;
  }
  const Sequence& seq = AirlockRun();
  const auto images = cli::LoadFrameImages(seq, cli::FrameImageMode::kRawGray8);
  Client admin(cluster.ProxyOptions());
  v1::Model model;
  if (!admin.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok()) return 1;
  std::vector<std::unique_ptr<Robot>> robots;
  RobotStreamOptions options;
  options.reconnect_max = std::chrono::milliseconds(500);
  for (int i = 0; i < n; ++i) {
    v1::Session session;
    const std::string id = "robot-" + std::to_string(i);
    if (!admin.CreateSession(SessionFor(seq, id, model.model_id()), &session).ok()) return 1;
    robots.push_back(std::make_unique<Robot>(cluster.ProxyOptions(), seq, images, id));
    robots.back()->Start(10, options);
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  StoreReader store(cluster.postgres().uri());
  std::vector<double> times;
  nlohmann::json per_kill = nlohmann::json::array();
  int unresumed = 0;
  for (int k = 0; k < kills; ++k) {
    const std::string victim_id = store.Owner(robots[k % n]->session());
    const int victim = cluster.ReplicaIndex(victim_id);
    if (victim < 0) continue;
    std::vector<Robot*> served;
    for (auto& r : robots) {
      if (store.Owner(r->session()) == victim_id) served.push_back(r.get());
    }
    const auto killed_at = std::chrono::steady_clock::now();
    const double killed_unix = UnixNow();
    cluster.replica(victim).Kill();
    nlohmann::json moves = nlohmann::json::array();
    for (Robot* r : served) {
      std::optional<Robot::Clock::time_point> resumed;
      while (!(resumed = r->FirstResultReceivedAfter(killed_unix)) &&
             std::chrono::steady_clock::now() - killed_at < std::chrono::seconds(30)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      if (!resumed) {
        ++unresumed;
        continue;
      }
      const double s = std::chrono::duration<double>(*resumed - killed_at).count();
      times.push_back(s);
      moves.push_back(s);
    }
    per_kill.push_back({{"victim", victim_id}, {"robots", served.size()}, {"failover_s", moves}});
    std::fprintf(stderr, "kill %d/%d: %s, %zu robots\n", k + 1, kills, victim_id.c_str(), served.size());
    if (!cluster.replica(victim).Start() || !cluster.proxy().WaitUp(3, std::chrono::seconds(20))) return 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(700 + 150 * (k % 5)));
  }
  for (auto& r : robots) r->Stop();
  int64_t acknowledged = 0, problems = 0, unanswered = 0;
  for (auto& r : robots) {
    for (const auto& a : r->answers()) acknowledged += a.result.has_error() ? 0 : 1;
    unanswered += r->sent() - static_cast<int64_t>(r->answers().size());
    problems += static_cast<int64_t>(CheckAgainstStore(*r, store.Results(r->session())).size());
  }
  std::sort(times.begin(), times.end());
  const nlohmann::json out = {{"kills", kills},
                              {"robot_moves", times.size()},
                              {"unresumed", unresumed},
                              {"failover_median_s", times.empty() ? 0.0 : times[times.size() / 2]},
                              {"failover_max_s", times.empty() ? 0.0 : times.back()},
                              {"acknowledged", acknowledged},
                              {"acknowledged_lost_or_changed", problems},
                              {"sent_unanswered", unanswered},
                              {"per_kill", per_kill}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace
}  // namespace ulysse::testing

int main(int argc, char** argv) {
  signal(SIGPIPE, SIG_IGN);
  const std::string mode = ulysse::testing::Flag(argc, argv, "mode", "");
  if (mode == "throughput") return ulysse::testing::Throughput(argc, argv);
  if (mode == "failover") return ulysse::testing::Failover(argc, argv);
  std::fprintf(stderr, "usage: bench_ha --mode throughput|failover [options] (see bench/ha.cc)\n");
  return 2;
}
