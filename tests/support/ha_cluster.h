#pragma once
// A multi-replica ulysse on loopback, with real processes: PostgreSQL
// (initdb into a temporary directory, served on a Unix socket there, run as
// the `postgres` system user when we are root, since PostgreSQL refuses to
// run as root), N ulysse-server replicas on that store, and HAProxy with the
// configuration of deploy/haproxy (its addresses set through the
// environment). Everything is stopped by the destructors. Used by the `ha`
// tests and by bench_ha.
#include <fcntl.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <netinet/in.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/server/http_get.h"
#include "tests/server/server_process.h"

namespace ulysse::testing {

inline std::string PgBinDir() {
  for (const char* dir : {"/usr/lib/postgresql/15/bin", "/usr/lib/postgresql/16/bin", "/usr/lib/postgresql/17/bin"}) {
    if (std::filesystem::exists(std::string(dir) + "/pg_ctl")) return dir;
  }
  return "";
}

// A free loopback TCP port (bound, then closed: good enough on a test machine).
inline int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

// Runs a command to its end with output into `log`; its exit code (-1: not run).
inline int RunCommand(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class PostgresProcess {
 public:
  PostgresProcess() {
    std::string pattern = "/tmp/ulysse-pg-XXXXXX";
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = pattern;
    if (geteuid() == 0) {
      const passwd* pg = getpwnam("postgres");
      if (!pg) throw std::runtime_error("no `postgres` system user: install postgresql (scripts/setup)");
      if (chown(dir_.c_str(), pg->pw_uid, pg->pw_gid) != 0) throw std::runtime_error("chown " + dir_.string());
    }
  }
  ~PostgresProcess() {
    Stop();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // initdb (first time), start, create the database; bounded.
  ::testing::AssertionResult Start() {
    const std::string bin = PgBinDir();
    if (bin.empty()) return ::testing::AssertionFailure() << "PostgreSQL 15 is not installed (scripts/setup)";
    if (!std::filesystem::exists(dir_ / "data" / "PG_VERSION")) {
      if (AsPostgres({bin + "/initdb", "-D", (dir_ / "data").string(), "-U", "ulysse", "--auth=trust", "-E", "UTF8",
                      "--no-sync"}) != 0) {
        return ::testing::AssertionFailure() << "initdb failed: " << ReadText(log());
      }
    }
    // Only the socket in our directory: no port to collide with anything.
    const std::string options = "-c listen_addresses='' -k " + dir_.string() + " -p 5432";
    if (AsPostgres({bin + "/pg_ctl", "-D", (dir_ / "data").string(), "-l", (dir_ / "server.log").string(), "-o",
                    options, "-w", "-t", "30", "start"}) != 0) {
      return ::testing::AssertionFailure() << "pg_ctl start failed: " << ReadText(log())
                                           << ReadText(dir_ / "server.log");
    }
    running_ = true;
    if (!created_) {
      if (AsPostgres({bin + "/createdb", "-h", dir_.string(), "-p", "5432", "-U", "ulysse", "ulysse"}) != 0) {
        return ::testing::AssertionFailure() << "createdb failed: " << ReadText(log());
      }
      created_ = true;
    }
    return ::testing::AssertionSuccess();
  }
  // A fast shutdown: open connections are closed, as in a restart.
  void Stop() {
    if (!running_) return;
    AsPostgres({PgBinDir() + "/pg_ctl", "-D", (dir_ / "data").string(), "-m", "fast", "-w", "-t", "30", "stop"});
    running_ = false;
  }
  // The libpq URI of the socket in our directory.
  std::string uri() const { return "postgresql://ulysse@/ulysse?host=" + dir_.string() + "&port=5432"; }
  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path log() const { return dir_ / "commands.log"; }
  // CPU seconds used so far by every process of the cluster (postmaster and
  // backends): the store's own cost, for bench_ha.
  double CpuSeconds() const {
    const long ticks = sysconf(_SC_CLK_TCK);
    double total = 0;
    const std::string pid = ReadText(dir_ / "data" / "postmaster.pid");
    const std::string postmaster = pid.substr(0, pid.find('\n'));
    for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::istringstream stat(ReadText(entry.path() / "stat"));
      std::string field;
      std::vector<std::string> fields;
      std::string line = stat.str();
      const size_t close = line.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream rest(line.substr(close + 2));
      while (rest >> field) fields.push_back(field);
      // fields[1] is the parent pid, [11] and [12] utime and stime.
      if (fields.size() < 13) continue;
      if (name != postmaster && fields[1] != postmaster) continue;
      total += (std::stod(fields[11]) + std::stod(fields[12])) / ticks;
    }
    return total;
  }

 private:
  int AsPostgres(std::vector<std::string> args) {
    if (geteuid() == 0) args.insert(args.begin(), {"/usr/sbin/runuser", "-u", "postgres", "--"});
    return RunCommand(args, log());
  }

  std::filesystem::path dir_;
  bool running_ = false;
  bool created_ = false;
};

class HaProxyProcess {
 public:
  HaProxyProcess(std::filesystem::path log, std::vector<std::string> replicas)
      : log_(std::move(log)), replicas_(std::move(replicas)), port_(FreePort()), stats_port_(FreePort()) {}
  ~HaProxyProcess() { Stop(); }

  ::testing::AssertionResult Start() {
    pid_ = fork();
    if (pid_ == 0) {
      setenv("ULYSSE_PROXY_BIND", ("127.0.0.1:" + std::to_string(port_)).c_str(), 1);
      setenv("ULYSSE_PROXY_STATS", ("127.0.0.1:" + std::to_string(stats_port_)).c_str(), 1);
      for (size_t i = 0; i < 3; ++i) {
        // Fewer replicas: the others point at a closed port and stay down.
        const std::string address = i < replicas_.size() ? replicas_[i] : "127.0.0.1:1";
        setenv(("ULYSSE_REPLICA_" + std::to_string(i + 1)).c_str(), address.c_str(), 1);
      }
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      const std::string config = std::string(ULYSSE_SOURCE_DIR) + "/deploy/haproxy/haproxy.cfg";
      execl("/usr/sbin/haproxy", "haproxy", "-f", config.c_str(), "-db", static_cast<char*>(nullptr));
      _exit(127);
    }
    if (!WaitUp(static_cast<int>(replicas_.size()), std::chrono::seconds(20))) {
      return ::testing::AssertionFailure() << "haproxy: replicas not up within 20 s: " << Stats() << ReadText(log_);
    }
    return ::testing::AssertionSuccess();
  }
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string Stats() const { return HttpGet(stats_port_, "/stats;csv"); }
  // Replicas the proxy has UP (its health checks passed).
  int Up() const {
    int up = 0;
    std::istringstream lines(Stats());
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("replicas,replica-", 0) == 0 && line.find(",UP,") != std::string::npos) ++up;
    }
    return up;
  }
  bool WaitUp(int n, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (Up() == n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  int pid() const { return pid_; }

 private:
  std::filesystem::path log_;
  std::vector<std::string> replicas_;
  int port_, stats_port_;
  int pid_ = -1;
};

// PostgreSQL, N replicas on it and the proxy in front.
class HaCluster {
 public:
  explicit HaCluster(int replicas = 3, std::vector<std::string> replica_args = {}) {
    for (int i = 0; i < replicas; ++i) {
      std::vector<std::string> args{"--store", pg_.uri(), "--replica-id", "replica-" + std::to_string(i + 1)};
      args.insert(args.end(), replica_args.begin(), replica_args.end());
      // Each its own folder: ServerProcess writes its logs beside the data directory.
      std::filesystem::create_directories(dir_.path() / ("replica-" + std::to_string(i + 1)));
      replicas_.push_back(
          std::make_unique<ServerProcess>(dir_.path() / ("replica-" + std::to_string(i + 1)) / "data", args));
    }
  }

  ::testing::AssertionResult Start() {
    if (auto r = pg_.Start(); !r) return r;
    std::vector<std::string> addresses;
    for (auto& r : replicas_) {
      if (auto s = r->Start(); !s) return s;
      addresses.push_back(r->address());
    }
    proxy_ = std::make_unique<HaProxyProcess>(dir_.path() / "haproxy.log", addresses);
    return proxy_->Start();
  }

  PostgresProcess& postgres() { return pg_; }
  HaProxyProcess& proxy() { return *proxy_; }
  ServerProcess& replica(int i) { return *replicas_[i]; }
  int replicas() const { return static_cast<int>(replicas_.size()); }
  // Which replica (index) a replica id names.
  int ReplicaIndex(const std::string& replica_id) const {
    for (int i = 0; i < replicas(); ++i) {
      if (replica_id == "replica-" + std::to_string(i + 1)) return i;
    }
    return -1;
  }
  ClientOptions ProxyOptions() const {
    ClientOptions o;
    o.target = proxy_->address();
    o.deadline = std::chrono::seconds(30);
    return o;
  }
  // The end of each replica's log and whether it still runs: what a failure message shows.
  std::string Tails() {
    std::string all;
    for (int i = 0; i < replicas(); ++i) {
      int status = 0;
      ServerProcess& r = *replicas_[i];
      const bool exited = r.pid() > 0 && waitpid(r.pid(), &status, WNOHANG) == r.pid();
      const std::string log = r.Log();
      all += "replica-" + std::to_string(i + 1) + (exited ? " EXITED status " + std::to_string(status) : "") +
             ":\n" + log.substr(log.size() > 3000 ? log.size() - 3000 : 0) + "\n";
    }
    return all;
  }
  std::string Logs() {
    std::string all;
    for (auto& r : replicas_) all += r->Log();
    return all + ReadText(dir_.path() / "haproxy.log");
  }

 private:
  PostgresProcess pg_;
  TempDir dir_;
  std::vector<std::unique_ptr<ServerProcess>> replicas_;
  std::unique_ptr<HaProxyProcess> proxy_;
};

}  // namespace ulysse::testing
