#pragma once
// Robots for the multi-replica tests and bench_ha: each its own session,
// channel and RobotStream, replaying the airlock run forwards and backwards
// (continuous motion) at a fixed rate, raw GRAY8 frames (no decoding: the
// two cores go to tracking), and every answer kept. Plus direct reads of the
// shared store, to check what the robots were told against what was committed.
#include <google/protobuf/util/message_differencer.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <ulysse/client.h>

#include "client/cli/sequence_messages.h"
#include "server/pg_connection.h"

namespace ulysse::testing {

// A result as stored: without what only the reply carries (persist time,
// reply time, worker CPU, replayed, overlay).
inline v1::Localization AsStored(v1::Localization r) {
  r.mutable_times()->clear_persist_ms();
  r.mutable_times()->clear_worker_cpu_ms();
  r.clear_server_reply_unix_s();
  r.clear_replayed();
  r.clear_overlay_png();
  return r;
}

inline bool SameResult(const v1::Localization& a, const v1::Localization& b) {
  return google::protobuf::util::MessageDifferencer::Equals(AsStored(a), AsStored(b));
}

inline double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Frame k of the ping-pong replay: 0 1 .. n-1 n-2 .. 1 0 1 ..
inline size_t PingPongIndex(int64_t k, size_t n) {
  if (n <= 1) return 0;
  const int64_t period = 2 * static_cast<int64_t>(n) - 2;
  const int64_t r = k % period;
  return static_cast<size_t>(r < static_cast<int64_t>(n) ? r : period - r);
}

class Robot {
 public:
  using Clock = std::chrono::steady_clock;
  struct Answer {
    Clock::time_point at;
    v1::Localization result;
  };

  Robot(const ClientOptions& options, const Sequence& seq, const std::vector<v1::Image>& images, std::string session)
      : seq_(seq), images_(images), session_(std::move(session)), client_(options) {}
  ~Robot() { Stop(); }

  // Starts sending at `rate_hz` on its own thread.
  void Start(double rate_hz, RobotStreamOptions options = {}) {
    options.session_id = session_;
    options.on_result = [this](v1::Localization r) {
      std::lock_guard lock(mutex_);
      answers_.push_back({Clock::now(), std::move(r)});
    };
    stream_ = client_.OpenRobotStream(options);
    sender_ = std::thread([this, rate_hz] {
      const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
      auto next = Clock::now();
      for (int64_t k = 0; !stop_; ++k) {
        std::this_thread::sleep_until(next);
        next += period;
        const size_t index = PingPongIndex(k, seq_.frames.size());
        if (!stream_->Send(cli::FrameFromSequence(seq_, index, k, session_, images_[index]))) break;
        sent_ = k + 1;
      }
      sender_done_ = true;
    });
  }
  // Stops sending and waits, at most `wait` in all, for the answers of what
  // was sent; then closes the stream. Returns within about `wait` whatever
  // the stream's state.
  void Stop(std::chrono::milliseconds wait = std::chrono::seconds(30)) {
    if (!stream_) return;
    stop_ = true;
    const auto deadline = Clock::now() + wait;
    // Not a join: the sender may be blocked in Send (max_in_flight frames
    // unanswered) on a stream that gets no answers, until Close. Joining it
    // before closing hung a test for good (HaFailover.KillNine, in ~Robot).
    while (!sender_done_ && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stream_->WaitAnswered(std::chrono::duration_cast<std::chrono::milliseconds>(
        std::max(Clock::duration::zero(), deadline - Clock::now())));
    stream_->Close();  // from here Send returns false: the sender ends
    if (sender_.joinable()) sender_.join();
    stats_ = stream_->stats();
    status_ = stream_->status();
    stream_.reset();
  }

  const std::string& session() const { return session_; }
  int64_t sent() const { return sent_; }
  std::vector<Answer> answers() const {
    std::lock_guard lock(mutex_);
    return answers_;
  }
  // When the first frame that a replica received after `t` (unix seconds)
  // was answered without error, or nullopt: an answer still in transit from
  // a replica killed at `t` does not count, nor a resend answered from the
  // history (its receive time is the first one's).
  std::optional<Clock::time_point> FirstResultReceivedAfter(double t) const {
    std::lock_guard lock(mutex_);
    for (const Answer& a : answers_) {
      if (!a.result.has_error() && a.result.server_receive_unix_s() > t) return a.at;
    }
    return std::nullopt;
  }
  size_t answered() const {
    std::lock_guard lock(mutex_);
    return answers_.size();
  }
  // The stream's counters: live while it runs, final once stopped.
  RobotStreamStats stats() const { return stream_ ? stream_->stats() : stats_; }
  grpc::Status status() const { return status_; }
  Client& client() { return client_; }

 private:
  const Sequence& seq_;
  const std::vector<v1::Image>& images_;
  std::string session_;
  Client client_;
  std::unique_ptr<RobotStream> stream_;
  std::thread sender_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> sender_done_{false};  // the sender's loop ended (Stop waits for it, bounded)
  std::atomic<int64_t> sent_{0};
  mutable std::mutex mutex_;
  std::vector<Answer> answers_;
  RobotStreamStats stats_;
  grpc::Status status_;
};

// Reads the shared store directly (not through a replica).
class StoreReader {
 public:
  explicit StoreReader(const std::string& uri) : conn_(server::ParsePgUri(uri), nullptr) {}

  std::map<int64_t, v1::Localization> Results(const std::string& session) {
    static const server::PgStatement kResults{"test_results",
                                              "SELECT sequence, result FROM results WHERE session_id = $1"};
    const server::PgResult r = conn_.Exec(kResults, {server::PgParam::Text(session)});
    std::map<int64_t, v1::Localization> out;
    for (int i = 0; i < r.Rows(); ++i) out[r.Int(i, 0)].ParseFromString(r.Bytes(i, 1));
    return out;
  }
  // The replica that holds the session's lease ("" when none).
  std::string Owner(const std::string& session) {
    static const server::PgStatement kOwner{"test_owner",
                                            "SELECT coalesce(owner, '') FROM sessions WHERE session_id = $1"};
    const server::PgResult r = conn_.Exec(kOwner, {server::PgParam::Text(session)});
    return r.Rows() ? r.Bytes(0, 0) : "";
  }
  int64_t LastSequence(const std::string& session) {
    static const server::PgStatement kLast{"test_last",
                                           "SELECT last_sequence FROM sessions WHERE session_id = $1"};
    const server::PgResult r = conn_.Exec(kLast, {server::PgParam::Text(session)});
    return r.Rows() ? r.Int(0, 0) : -2;
  }

 private:
  server::PgConnection conn_;
};

// What a robot was told against what the store has: every acknowledged
// frame is stored with the same result, and a frame answered twice (a resend
// answered from the history) was answered the same. Failures, as text.
inline std::vector<std::string> CheckAgainstStore(const Robot& robot,
                                                  const std::map<int64_t, v1::Localization>& stored) {
  std::vector<std::string> problems;
  std::map<int64_t, v1::Localization> first;
  for (const Robot::Answer& a : robot.answers()) {
    if (a.result.has_error()) continue;
    const int64_t seq = a.result.sequence();
    auto [it, inserted] = first.emplace(seq, a.result);
    if (!inserted && !SameResult(it->second, a.result)) {
      problems.push_back(robot.session() + " frame " + std::to_string(seq) + " answered twice, differently");
    }
    auto s = stored.find(seq);
    if (s == stored.end()) {
      problems.push_back(robot.session() + " frame " + std::to_string(seq) + " acknowledged but not in the store");
    } else if (!SameResult(s->second, a.result)) {
      problems.push_back(robot.session() + " frame " + std::to_string(seq) + " stored differently than answered");
    }
  }
  return problems;
}

}  // namespace ulysse::testing
