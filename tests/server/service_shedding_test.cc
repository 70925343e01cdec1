// Past saturation the server sheds load: a frame that waited longer than
// --max-queue-wait-ms for a worker is answered RESOURCE_EXHAUSTED unprocessed,
// and the session is exactly as if that frame had never been sent. One worker
// and many robots sending their whole run at once make sure the limit is hit.
#include <gtest/gtest.h>

#include <regex>
#include <thread>

#include "tests/server/http_get.h"
#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

TEST(ServiceShedding, OverloadIsShedWithResourceExhaustedAndChangesNothing) {
  TempDir dir;
  const Sequence& seq = AirlockRun();
  ServerProcess server(dir.path() / "data", {"--worker-threads", "1", "--max-queue-wait-ms", "5",
                                                 "--metrics-address", "127.0.0.1:0"});
  ASSERT_TRUE(server.Start());
  std::smatch m;
  const std::string log = server.Log();
  ASSERT_TRUE(std::regex_search(log, m, std::regex("\"metrics_port\":([0-9]+)"))) << log;
  const int metrics_port = std::stoi(m[1]);
  Client admin(server.Options());
  v1::Model model;
  ASSERT_TRUE(admin.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok());

  constexpr int kRobots = 12;
  const int n = static_cast<int>(seq.frames.size());
  for (int k = 0; k < kRobots; ++k) {
    v1::Session s;
    ASSERT_TRUE(admin.CreateSession(SessionFor(seq, "robot-" + std::to_string(k), model.model_id()), &s).ok());
  }
  std::vector<std::vector<v1::Localization>> results(kRobots);
  std::vector<std::thread> robots;
  for (int k = 0; k < kRobots; ++k) {
    robots.emplace_back([&, k] {
      Client client(server.Options());
      auto stream = client.OpenRobotStream();
      const std::string id = "robot-" + std::to_string(k);
      std::thread sender([&] {
        for (int i = 0; i < n; ++i) {
          if (!stream->Send(FrameOf(seq, id, i, i))) return;
        }
      });
      for (int i = 0; i < n; ++i) {
        v1::Localization r;
        if (!stream->Next(&r, std::chrono::seconds(60))) break;
        results[k].push_back(r);
      }
      sender.join();
    });
  }
  for (auto& t : robots) t.join();

  int shed = 0, processed = 0;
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
        EXPECT_NE(r.error().message().find("waited"), std::string::npos) << r.error().message();
        ++shed;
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

  // Once the burst is over a frame is processed again: shedding is not a
  // state. (A few tries: a loaded test machine may delay even an idle
  // worker's wake-up past the 5 ms limit.)
  grpc::Status again;
  v1::Localization r;
  for (int attempt = 0; attempt < 10; ++attempt) {
    again = admin.LocalizeFrame(FrameOf(seq, "robot-0", n - 1, n + attempt), &r);
    if (again.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED) break;
    ++shed;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(again.ok()) << again.error_message();
  EXPECT_GE(r.sequence(), n);

  // Operators see it: the shed counter holds exactly the refused frames.
  const std::string metrics = HttpGet(metrics_port, "/metrics");
  ASSERT_TRUE(std::regex_search(metrics, m, std::regex("\nulysse_frames_shed_total ([0-9.e+]+)"))) << metrics;
  EXPECT_EQ(std::stod(m[1]), shed);
  EXPECT_EQ(server.Stop(), 0) << server.Log();
}

}  // namespace
}  // namespace ulysse::testing
