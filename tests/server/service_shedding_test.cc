// Past saturation the server sheds load: a frame that would wait longer than
// --max-queue-wait-ms behind other robots' frames is answered at once
// RESOURCE_EXHAUSTED unprocessed, and the session is exactly as if that frame
// had never been sent. One worker and many robots sending their whole run at
// once make sure the limit is hit; a resent frame and a lone robot sending
// ahead are not shed. A robot's stream, told its frames are refused for want of
// capacity, keeps one in flight and skips the older of those waiting: they
// never reach the server.
#include <gtest/gtest.h>

#include <regex>
#include <thread>

#include "tests/server/http_get.h"
#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

// The one-worker server with a metrics endpoint and the run's model uploaded.
struct OneWorker {
  explicit OneWorker(const char* max_queue_wait_ms)
      : server(dir.path() / "data", {"--worker-threads", "1", "--max-queue-wait-ms", max_queue_wait_ms,
                                     "--metrics-address", "127.0.0.1:0"}) {}
  void Start(int sessions) {
    ASSERT_TRUE(server.Start());
    std::smatch m;
    const std::string log = server.Log();
    ASSERT_TRUE(std::regex_search(log, m, std::regex("\"metrics_port\":([0-9]+)"))) << log;
    metrics_port = std::stoi(m[1]);
    Client admin(server.Options());
    ASSERT_TRUE(admin.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok());
    for (int k = 0; k < sessions; ++k) {
      v1::Session s;
      ASSERT_TRUE(admin.CreateSession(SessionFor(seq, "robot-" + std::to_string(k), model.model_id()), &s).ok());
    }
  }
  TempDir dir;
  const Sequence& seq = AirlockRun();
  ServerProcess server;
  int metrics_port = 0;
  v1::Model model;
};

TEST(ServiceShedding, OverloadIsShedWithResourceExhaustedAndChangesNothing) {
  constexpr int kRobots = 12;
  OneWorker one("5");
  ASSERT_NO_FATAL_FAILURE(one.Start(kRobots));
  const Sequence& seq = one.seq;
  ServerProcess& server = one.server;
  Client admin(server.Options());
  std::smatch m;
  const int metrics_port = one.metrics_port;
  const int n = static_cast<int>(seq.frames.size());
  // Every robot sends the whole run at once, sequence numbers from `first`.
  const auto burst = [&](int first) {
    std::vector<std::vector<v1::Localization>> results(kRobots);
    std::vector<std::thread> robots;
    for (int k = 0; k < kRobots; ++k) {
      robots.emplace_back([&, k] {
        Client client(server.Options());
        const std::string id = "robot-" + std::to_string(k);
        std::vector<v1::Frame> frames;
        for (int i = 0; i < n; ++i) frames.push_back(FrameOf(seq, id, i, first + i));
        results[k] = StreamFrames(client, std::move(frames));
      });
    }
    for (auto& t : robots) t.join();
    return results;
  };
  const std::vector<std::vector<v1::Localization>> results = burst(0);

  int shed = 0, skipped = 0, processed = 0;
  for (int k = 0; k < kRobots; ++k) {
    const std::string id = "robot-" + std::to_string(k);
    ASSERT_EQ(static_cast<int>(results[k].size()), n) << id << ": every frame gets an answer";
    int64_t last_processed = -1;
    int processed_here = 0;
    for (const v1::Localization& r : results[k]) {
      EXPECT_EQ(r.session_id(), id);
      if (r.has_error()) {
        ASSERT_EQ(r.error().code(), static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED)) << r.error().message();
        EXPECT_NE(r.error().message().find("over capacity"), std::string::npos) << r.error().message();
        if (r.error().message().find("skipped by the client") != std::string::npos) {
          ++skipped;  // never sent
        } else {
          EXPECT_NE(r.error().message().find("would wait"), std::string::npos) << r.error().message();
          ++shed;
        }
      } else {
        last_processed = std::max<int64_t>(last_processed, r.sequence());
        ++processed_here;
      }
    }
    processed += processed_here;
    // The session saw only the processed frames.
    v1::Session s;
    ASSERT_TRUE(admin.GetSession(id, &s).ok());
    EXPECT_EQ(s.last_sequence(), last_processed) << id;
    EXPECT_EQ(s.stats().frames(), processed_here) << id;
  }
  EXPECT_GT(shed, 0) << "one worker and " << kRobots << " robots bursting: some frames must be shed";
  EXPECT_GT(processed, 0);

  // Operators see it: the shed counter holds exactly the refused frames (the
  // frames the streams skipped never reached the server).
  const std::string metrics = HttpGet(metrics_port, "/metrics");
  ASSERT_TRUE(std::regex_search(metrics, m, std::regex("\nulysse_frames_shed_total ([0-9.e+]+)"))) << metrics;
  EXPECT_EQ(std::stod(m[1]), shed);

  // A resent frame is answered from the history even while the server sheds
  // a second burst: it costs nothing and a robot must get its stored result.
  {
    int64_t resent_sequence = -1;
    std::string resent_session;
    for (const auto& robot : results) {
      for (const v1::Localization& r : robot) {
        if (!r.has_error()) {
          resent_sequence = r.sequence();
          resent_session = r.session_id();
        }
      }
    }
    ASSERT_GE(resent_sequence, 0);
    std::thread second([&] { burst(n); });
    for (int attempt = 0; attempt < 10; ++attempt) {
      v1::Localization r;
      const grpc::Status st = admin.LocalizeFrame(FrameOf(seq, resent_session, 0, resent_sequence), &r);
      ASSERT_TRUE(st.ok()) << "resend " << attempt << ": " << st.error_message();
      EXPECT_TRUE(r.replayed());
      EXPECT_EQ(r.sequence(), resent_sequence);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    second.join();
  }

  // Once the bursts are over, one robot alone sends its whole run at once: its
  // frames queue behind each other far beyond 5 ms, but no other robot
  // waits, so none is shed. Shedding is not a state.
  {
    std::vector<v1::Frame> frames;
    for (int i = 0; i < n; ++i) frames.push_back(FrameOf(seq, "robot-0", i, 2 * n + i));
    const std::vector<v1::Localization> answers = StreamFrames(admin, std::move(frames));
    ASSERT_EQ(static_cast<int>(answers.size()), n);
    for (int i = 0; i < n; ++i) {
      const v1::Localization& r = answers[i];
      EXPECT_FALSE(r.has_error()) << "frame " << r.sequence() << ": " << r.error().message();
      EXPECT_EQ(r.sequence(), 2 * n + i);
    }
  }

  EXPECT_EQ(server.Stop(), 0) << server.Log();
}

TEST(ServiceShedding, OverCapacityAStreamSkipsItsOlderUnsentFramesAndTheServerNeverSeesThem) {
  // Robots sending three passes over the run at once, flat out: far past the
  // one worker. With skipping off (the second half), every frame is written.
  constexpr int kRobots = 8;
  OneWorker one("1");
  ASSERT_NO_FATAL_FAILURE(one.Start(2 * kRobots));
  const Sequence& seq = one.seq;
  ServerProcess& server = one.server;
  Client admin(server.Options());
  std::smatch m;
  const int n = static_cast<int>(seq.frames.size());
  std::vector<std::vector<v1::Localization>> results(2 * kRobots);
  std::vector<RobotStreamStats> stats(2 * kRobots);
  const auto burst = [&](int from, bool skip) {
    std::vector<std::thread> robots;
    for (int k = from; k < from + kRobots; ++k) {
      robots.emplace_back([&, k, skip] {
        Client client(server.Options());
        const std::string id = "robot-" + std::to_string(k);
        std::vector<v1::Frame> frames;
        for (int i = 0; i < 3 * n; ++i) frames.push_back(FrameOf(seq, id, i % n, i));
        RobotStreamOptions options;
        options.skip_when_over_capacity = skip;
        results[k] = StreamFrames(client, std::move(frames), std::chrono::seconds(60), options, &stats[k]);
      });
    }
    for (auto& t : robots) t.join();
  };
  burst(0, true);
  burst(kRobots, false);

  int64_t skipped_on = 0, shed = 0;
  for (int k = 0; k < 2 * kRobots; ++k) {
    const std::string id = "robot-" + std::to_string(k);
    const bool skip = k < kRobots;
    ASSERT_EQ(static_cast<int>(results[k].size()), 3 * n) << id << ": every frame gets an answer";
    int64_t skipped_here = 0, processed_here = 0;
    for (int i = 0; i < 3 * n; ++i) {
      const v1::Localization& r = results[k][i];
      EXPECT_EQ(r.sequence(), i) << id << ": answers in order, skipped ones included";
      EXPECT_EQ(r.session_id(), id);
      if (!r.has_error()) {
        ++processed_here;
        continue;
      }
      ASSERT_EQ(r.error().code(), static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED)) << r.error().message();
      if (r.error().message().find("skipped by the client") != std::string::npos) {
        ++skipped_here;
      } else {
        ++shed;
      }
    }
    EXPECT_EQ(stats[k].skipped, skipped_here) << id;
    EXPECT_EQ(stats[k].sent, 3 * n) << id;
    EXPECT_EQ(stats[k].written, 3 * n - skipped_here) << id << ": a skipped frame is never written";
    if (!skip) {
      EXPECT_EQ(skipped_here, 0) << id;
    }
    if (skip) skipped_on += skipped_here;
    // The session saw only the processed frames.
    v1::Session s;
    ASSERT_TRUE(admin.GetSession(id, &s).ok());
    EXPECT_EQ(s.stats().frames(), processed_here) << id;
  }
  EXPECT_GT(skipped_on, 0) << kRobots << " robots flat out on one worker with a 1 ms wait limit: frames are skipped";
  // The server refused exactly the frames it was sent and shed.
  const std::string metrics = HttpGet(one.metrics_port, "/metrics");
  ASSERT_TRUE(std::regex_search(metrics, m, std::regex("\nulysse_frames_shed_total ([0-9.e+]+)"))) << metrics;
  EXPECT_EQ(std::stod(m[1]), shed);
  EXPECT_EQ(server.Stop(), 0) << server.Log();
}

}  // namespace
}  // namespace ulysse::testing
