// RobotStream::Close (and so its destructor) must return promptly whatever
// the connection is doing, and wake every thread waiting on the stream: a
// Send held by max_in_flight returns false. HaFailover.KillNine once hung for
// 23 minutes in ~Robot, joining a sender blocked in Send on a stream that got
// no answers, with the stream's thread waiting too. Here the states that can
// hold a stream are made on purpose with an in-process gRPC server on
// loopback: a server that reads frames and never answers, one that never
// reads (writes held by flow control), and an address where nothing listens
// (a long reconnection backoff). Every wait is bounded: a hang fails the test.
#include <gtest/gtest.h>
#include <grpcpp/grpcpp.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <ulysse/client.h>

#include "tests/support/ha_fleet.h"

namespace ulysse::testing {
namespace {

using namespace std::chrono_literals;

// Generous: a prompt Close takes milliseconds; a hung one never returns.
constexpr auto kBound = 10s;

// A Localizer whose Localize accepts the call and never answers.
class SilentLocalizer final : public v1::Localizer::Service {
 public:
  enum class Mode {
    kReadNeverAnswer,  // reads every frame (the client's writes complete)
    kNeverRead,        // reads nothing (the client's writes stop on flow control)
  };
  explicit SilentLocalizer(Mode mode) : mode_(mode) {}

  grpc::Status Localize(grpc::ServerContext* context,
                        grpc::ServerReaderWriter<v1::Localization, v1::Frame>* stream) override {
    ++calls_;
    if (mode_ == Mode::kReadNeverAnswer) {
      v1::Frame frame;
      while (stream->Read(&frame)) ++frames_;  // false once the client cancels or the server shuts down
    } else {
      while (!context->IsCancelled()) std::this_thread::sleep_for(5ms);
    }
    return grpc::Status(grpc::StatusCode::CANCELLED, "never answers");
  }

  int calls() const { return calls_; }
  int frames() const { return frames_; }

 private:
  const Mode mode_;
  std::atomic<int> calls_{0};
  std::atomic<int> frames_{0};
};

class SilentServer {
 public:
  explicit SilentServer(SilentLocalizer::Mode mode) : service_(mode) {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
  }
  ~SilentServer() { Shutdown(); }
  void Shutdown() {
    // Calls still open are cancelled after the deadline: the handlers return.
    if (server_) server_->Shutdown(std::chrono::system_clock::now() + 1s);
    server_.reset();
  }
  bool ok() const { return server_ != nullptr && port_ > 0; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  const SilentLocalizer& service() const { return service_; }

 private:
  SilentLocalizer service_;
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
};

// A loopback port bound but not listening while this lives: connecting to it
// is refused at once, and no other test can take it meanwhile.
class RefusingPort {
 public:
  RefusingPort() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    socklen_t len = sizeof(addr);
    if (fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
      port_ = ntohs(addr.sin_port);
    }
  }
  ~RefusingPort() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return port_ > 0; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  int fd_ = -1;
  int port_ = 0;
};

ClientOptions OptionsFor(const std::string& address) {
  ClientOptions o;
  o.target = address;
  o.retry_unavailable = false;
  return o;
}

v1::Frame MakeFrame(int64_t sequence, size_t image_bytes = 64) {
  v1::Frame f;
  f.set_session_id("robot-close");
  f.set_sequence(sequence);
  f.set_timestamp(0.1 * static_cast<double>(sequence));
  f.mutable_image()->set_encoded(std::string(image_bytes, '\x5a'));
  return f;
}

// For a wait that, when it fails, never ends (a Close stuck in a join, a Send
// never woken): the future's destructor would wait for the hung thread too,
// so a failure is reported and the test program exits at once.
template <typename T>
void MustReturn(std::future<T>& f, const std::string& what) {
  if (f.wait_for(kBound) == std::future_status::ready) return;
  ADD_FAILURE() << what << " did not return within 10 s";
  std::fprintf(stderr, "%s: hung; exiting (a hung thread cannot be joined)\n", what.c_str());
  std::fflush(stderr);
  std::_Exit(1);
}

// Polls `done` every 5 ms for at most `bound`: true once it holds.
template <typename F>
bool Eventually(F done, std::chrono::milliseconds bound = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + bound;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

// Sends frames until Send refuses one (at most `limit`); the number accepted.
std::future<int> SendUntilRefused(RobotStream* stream, int limit, size_t image_bytes = 64) {
  return std::async(std::launch::async, [stream, limit, image_bytes] {
    int accepted = 0;
    while (accepted < limit && stream->Send(MakeFrame(accepted, image_bytes))) ++accepted;
    return accepted;
  });
}

TEST(RobotStreamClose, ReturnsAndFailsTheBlockedSendOnAServerThatReadsButNeverAnswers) {
  SilentServer server(SilentLocalizer::Mode::kReadNeverAnswer);
  ASSERT_TRUE(server.ok());
  Client client(OptionsFor(server.address()));
  RobotStreamOptions options;
  options.max_in_flight = 2;
  options.session_id = "robot-close";
  auto stream = client.OpenRobotStream(options);
  auto sender = SendUntilRefused(stream.get(), 100);
  // Both frames reached the server; the third Send waits for room that never comes.
  ASSERT_TRUE(Eventually([&] { return server.service().frames() == 2; }));
  EXPECT_EQ(stream->stats().sent, 2);
  EXPECT_EQ(sender.wait_for(200ms), std::future_status::timeout) << "Send returned with no room";

  auto closed = std::async(std::launch::async, [&] { stream->Close(); });
  MustReturn(closed, "Close");
  MustReturn(sender, "Send, after Close");
  EXPECT_EQ(sender.get(), 2);
  EXPECT_FALSE(stream->Send(MakeFrame(99)));
  EXPECT_TRUE(stream->status().ok()) << "closing is not a failure: " << stream->status().error_message();
  stream.reset();  // the destructor's Close, after Close: returns too
}

TEST(RobotStreamClose, ReturnsWhileItsWritesAreHeldByFlowControl) {
  SilentServer server(SilentLocalizer::Mode::kNeverRead);
  ASSERT_TRUE(server.ok());
  Client client(OptionsFor(server.address()));
  RobotStreamOptions options;
  options.max_in_flight = 8;
  options.session_id = "robot-close";
  auto stream = client.OpenRobotStream(options);
  // 8 frames of 2 MB, far beyond what HTTP/2 flow control lets through to a
  // peer that reads nothing: the stream's writer is stuck in a Write.
  auto sender = SendUntilRefused(stream.get(), 100, 2 << 20);
  ASSERT_TRUE(Eventually([&] { return server.service().calls() == 1 && stream->stats().sent == 8; }));
  ASSERT_TRUE(Eventually([&] { return stream->stats().written >= 1; }));
  EXPECT_EQ(sender.wait_for(200ms), std::future_status::timeout) << "Send returned with no room";

  auto closed = std::async(std::launch::async, [&] { stream.reset(); });  // the destructor closes
  MustReturn(closed, "~RobotStream");
  MustReturn(sender, "Send, after Close");
  EXPECT_EQ(sender.get(), 8);
}

TEST(RobotStreamClose, ReturnsWhileTheStreamWaitsALongBackoffToConnect) {
  RefusingPort nowhere;
  ASSERT_TRUE(nowhere.ok());
  Client client(OptionsFor(nowhere.address()));
  RobotStreamOptions options;
  options.max_in_flight = 1;
  options.session_id = "robot-close";
  // The stream's thread waits for the channel a backoff step at a time: here
  // the first step is already 30 s, three times the bound.
  options.reconnect_initial = 30s;
  options.reconnect_max = 30s;
  options.give_up = 120s;
  auto stream = client.OpenRobotStream(options);
  auto sender = SendUntilRefused(stream.get(), 100);
  ASSERT_TRUE(Eventually([&] { return stream->stats().sent == 1; }));
  EXPECT_EQ(sender.wait_for(200ms), std::future_status::timeout) << "Send returned with no room";

  auto closed = std::async(std::launch::async, [&] { stream->Close(); });
  ASSERT_EQ(closed.wait_for(kBound), std::future_status::ready) << "Close waited out the backoff";
  MustReturn(sender, "Send, after Close");
  EXPECT_EQ(sender.get(), 1);
  EXPECT_EQ(stream->stats().written, 0);
}

TEST(RobotStreamClose, WakesAThreadWaitingForAnswers) {
  SilentServer server(SilentLocalizer::Mode::kReadNeverAnswer);
  ASSERT_TRUE(server.ok());
  Client client(OptionsFor(server.address()));
  RobotStreamOptions options;
  options.session_id = "robot-close";
  auto stream = client.OpenRobotStream(options);
  ASSERT_TRUE(stream->Send(MakeFrame(0)));
  ASSERT_TRUE(Eventually([&] { return server.service().frames() == 1; }));
  // Longer than the bound, so that only Close can end it in time.
  auto waiter = std::async(std::launch::async, [&] { return stream->WaitAnswered(30s); });
  EXPECT_EQ(waiter.wait_for(200ms), std::future_status::timeout) << "WaitAnswered returned unanswered";

  auto closed = std::async(std::launch::async, [&] { stream->Close(); });
  MustReturn(closed, "Close");
  ASSERT_EQ(waiter.wait_for(kBound), std::future_status::ready) << "WaitAnswered not woken by Close";
  EXPECT_FALSE(waiter.get()) << "the frame was abandoned, not answered";
}

TEST(RobotStreamClose, ConcurrentClosesAllReturn) {
  SilentServer server(SilentLocalizer::Mode::kReadNeverAnswer);
  ASSERT_TRUE(server.ok());
  Client client(OptionsFor(server.address()));
  RobotStreamOptions options;
  options.max_in_flight = 1;
  options.session_id = "robot-close";
  for (int round = 0; round < 20; ++round) {
    auto stream = client.OpenRobotStream(options);
    ASSERT_TRUE(stream->Send(MakeFrame(round)));
    ASSERT_TRUE(Eventually([&] { return server.service().frames() == round + 1; }));  // closed mid-call
    auto sender = SendUntilRefused(stream.get(), 100);
    // Three closers at once: exactly one joins the stream's thread, the
    // others wait for it; none may throw (a second join) or hang.
    std::vector<std::future<void>> closers;
    for (int i = 0; i < 3; ++i) closers.push_back(std::async(std::launch::async, [&] { stream->Close(); }));
    for (auto& c : closers) {
      MustReturn(c, "Close, one of three at once, round " + std::to_string(round));
      c.get();  // rethrows what Close threw
    }
    MustReturn(sender, "Send, after Close, round " + std::to_string(round));
    EXPECT_EQ(sender.get(), 0) << "round " << round;
  }
}

// The hang as HaFailover met it: Robot::Stop (and ~Robot) with its sender
// blocked in Send on a stream that gets no answers.
TEST(RobotStreamClose, RobotStopReturnsWhenItsStreamGetsNoAnswers) {
  SilentServer server(SilentLocalizer::Mode::kReadNeverAnswer);
  ASSERT_TRUE(server.ok());
  Sequence seq;
  seq.frames = {FrameRef{0.0, {}}, FrameRef{0.1, {}}, FrameRef{0.2, {}}};
  std::vector<v1::Image> images(seq.frames.size());
  for (auto& image : images) image.set_encoded(std::string(64, '\x5a'));
  auto robot = std::make_unique<Robot>(OptionsFor(server.address()), seq, images, "robot-close");
  RobotStreamOptions options;
  options.max_in_flight = 2;
  // Only for the failure path below: once the server is gone the stream
  // fails within seconds, which ends a hung Stop.
  options.give_up = 2s;
  robot->Start(/*rate_hz=*/200, options);
  ASSERT_TRUE(Eventually([&] { return server.service().frames() == 2 && robot->sent() == 2; }));

  auto stopped = std::async(std::launch::async, [&] { robot->Stop(/*wait=*/500ms); });
  const bool returned = stopped.wait_for(kBound) == std::future_status::ready;
  if (!returned) server.Shutdown();  // unblocks the hung Stop, so that the test ends and reports
  ASSERT_TRUE(returned) << "Robot::Stop hung with its sender blocked in Send";
  EXPECT_EQ(robot->sent(), 2);
  EXPECT_TRUE(robot->status().ok()) << robot->status().error_message();
  EXPECT_EQ(robot->stats().sent, 2);
  EXPECT_EQ(robot->answered(), 0u);
  robot.reset();  // ~Robot after Stop: returns at once
}

}  // namespace
}  // namespace ulysse::testing
