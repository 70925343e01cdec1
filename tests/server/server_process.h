#pragma once
// Test fixture helpers: the real ulysse-server binary started on a free
// loopback port (127.0.0.1:0, the bound port read back from its JSON log)
// with a temporary data directory, stopped by SIGTERM or killed by SIGKILL;
// and a small simulated airlock run generated once per test executable.
#include <algorithm>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <ulysse/client.h>

#include "client/cli/sequence_messages.h"
#include "core/io/sequence.h"
#include "sim/run_generator.h"
#include "sim/site.h"

namespace ulysse::testing {

// mkdtemp under $TMPDIR or /tmp; removed by the destructor.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base ? base : "/tmp") + "/ulysse-server-test-XXXXXX";
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
    path_ = buf.data();
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string ServerBinary() { return std::string(ULYSSE_BINARY_DIR) + "/server/ulysse-server"; }

class ServerProcess {
 public:
  // `data_dir` persists across Start/Stop (restarts); `port` 0: a free one.
  explicit ServerProcess(std::filesystem::path data_dir, std::vector<std::string> extra_args = {})
      : data_dir_(std::move(data_dir)), extra_(std::move(extra_args)) {}
  ~ServerProcess() {
    if (pid_ > 0) Kill();
  }

  // Starts and waits (bounded) for the "listening" log line. Reuses the last
  // port on a restart so that clients reconnect to the same address.
  ::testing::AssertionResult Start() {
    log_ = data_dir_.parent_path() / ("server-" + std::to_string(++starts_) + ".log");
    std::vector<std::string> args{ServerBinary(), "--listen-address", "127.0.0.1:" + std::to_string(port_),
                                  "--data-dir", data_dir_.string(), "--log-level", "info"};
    // Load shedding would make these tests' bursts depend on the machine's
    // speed: it is off unless a test asks for it (service_shedding_test).
    if (std::find(extra_.begin(), extra_.end(), "--max-queue-wait-ms") == extra_.end()) {
      args.insert(args.end(), {"--max-queue-wait-ms", "600000"});
    }
    args.insert(args.end(), extra_.begin(), extra_.end());
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 2);
      dup2(fd, 1);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    static const std::regex kPort("\"event\":\"listening\".*\"port\":([0-9]+)");
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return ::testing::AssertionFailure() << "ulysse-server exited at start: " << Log();
      }
      std::smatch m;
      const std::string log = Log();
      if (std::regex_search(log, m, kPort)) {
        port_ = std::stoi(m[1]);
        return ::testing::AssertionSuccess();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return ::testing::AssertionFailure() << "ulysse-server did not report listening within 20 s: " << Log();
  }

  // SIGTERM and wait (bounded); returns the exit code (-1: timeout, killed).
  int Stop(std::chrono::milliseconds timeout = std::chrono::seconds(20)) { return Signal(SIGTERM, timeout); }
  // SIGKILL: no chance to flush anything.
  void Kill() { Signal(SIGKILL, std::chrono::seconds(10)); }
  bool running() const { return pid_ > 0; }
  int pid() const { return pid_; }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string Log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  ClientOptions Options(const std::string& token = "") const {
    ClientOptions o;
    o.target = address();
    o.token = token;
    o.deadline = std::chrono::seconds(30);
    return o;
  }

 private:
  int Signal(int sig, std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        if (WIFEXITED(status)) return WEXITSTATUS(status);
        return 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return -1;
  }

  std::filesystem::path data_dir_;
  std::vector<std::string> extra_;
  std::filesystem::path log_;
  int pid_ = -1;
  int port_ = 0;
  int starts_ = 0;
};

// A short simulated airlock run. Rendering takes ~1 s per frame, so it is
// rendered once into the build tree (test-cache/) and shared by every test
// executable; concurrent first runs each render into a private folder and
// the first rename wins.
inline const Sequence& AirlockRun(int frames = 12) {
  static Sequence seq = [&] {
    namespace fs = std::filesystem;
    const fs::path cache = fs::path(ULYSSE_BINARY_DIR) / "test-cache" / ("airlock-" + std::to_string(frames) + "-seed7");
    if (!fs::exists(cache / "sequence.yaml")) {
      fs::create_directories(cache.parent_path());
      const fs::path tmp = cache.string() + ".tmp-" + std::to_string(getpid());
      sim::Site site = sim::LoadSite(std::string(ULYSSE_DATA_DIR) + "/sites/airlock");
      sim::RunOptions options;
      options.frames = frames;
      options.seed = 7;
      sim::GenerateRun(site, options, tmp);
      std::error_code ec;
      fs::rename(tmp, cache, ec);
      if (ec) fs::remove_all(tmp, ec);  // another process won
    }
    return LoadSequence(cache);
  }();
  return seq;
}

// The CLI's translation of a sequence into messages (one implementation for
// the tools and the tests), under the tests' short names.
inline v1::Pose ToPose(const Rigid3& r) { return cli::ToPose(r); }
inline Rigid3 FromPose(const v1::Pose& p) { return cli::ToRigid(p); }

inline v1::CreateSessionRequest SessionFor(const Sequence& seq, const std::string& id, const std::string& model_id) {
  return cli::SessionRequestFromSequence(seq, id, model_id);
}

inline v1::Frame FrameOf(const Sequence& seq, const std::string& session, size_t index, int64_t sequence) {
  v1::Image image;
  image.set_encoded(ReadFileBytes(seq.frames[index].path.string()));
  return cli::FrameFromSequence(seq, index, sequence, session, image);
}

// Streams `frames` through one RobotStream of `client`, sending from a
// second thread while reading the answers as a robot does. Returns the
// answers in order: fewer than the frames when one does not come within
// `timeout` or the stream fails.
inline std::vector<v1::Localization> StreamFrames(Client& client, std::vector<v1::Frame> frames,
                                                  std::chrono::seconds timeout = std::chrono::seconds(60),
                                                  const RobotStreamOptions& options = {},
                                                  RobotStreamStats* stats = nullptr) {
  const size_t n = frames.size();
  auto stream = client.OpenRobotStream(options);
  std::thread sender([&] {
    for (v1::Frame& f : frames) {
      if (!stream->Send(std::move(f))) return;
    }
  });
  std::vector<v1::Localization> answers;
  for (size_t i = 0; i < n; ++i) {
    v1::Localization r;
    if (!stream->Next(&r, timeout)) break;
    answers.push_back(std::move(r));
  }
  sender.join();
  if (stats) *stats = stream->stats();
  return answers;
}

inline const StampedPose* TruthAt(const Sequence& seq, double t) { return FindNearestPose(seq.groundtruth, t); }

}  // namespace ulysse::testing
