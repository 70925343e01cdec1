// The Prometheus endpoint of the real ulysse-server: frames streamed through
// the client library, then /metrics fetched over plain HTTP on loopback. The
// counters must match what was sent, the histograms must be consistent, and
// no robot, session or model id may appear anywhere in the exposition.
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>

#include "tests/server/http_get.h"
#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

// One sample line of the text format: name, labels, value.
struct Sample {
  std::string name;
  std::map<std::string, std::string> labels;
  double value = 0;
};

std::vector<Sample> ParseExposition(const std::string& body) {
  std::vector<Sample> samples;
  static const std::regex kLine(R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([^}]*)\})? ([^ ]+).*$)");
  static const std::regex kLabel(R"re(([a-zA-Z_][a-zA-Z0-9_]*)="([^"]*)")re");
  std::istringstream in(body);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::smatch m;
    if (!std::regex_match(line, m, kLine)) {
      ADD_FAILURE() << "unparsable exposition line: " << line;
      continue;
    }
    Sample s;
    s.name = m[1];
    const std::string labels = m[3];
    for (auto it = std::sregex_iterator(labels.begin(), labels.end(), kLabel); it != std::sregex_iterator(); ++it) {
      s.labels[(*it)[1]] = (*it)[2];
    }
    s.value = std::stod(m[4]);
    samples.push_back(std::move(s));
  }
  return samples;
}

// The value of the sample `name` whose labels include `labels`; NaN if none.
double Value(const std::vector<Sample>& samples, const std::string& name,
             const std::map<std::string, std::string>& labels = {}) {
  for (const Sample& s : samples) {
    if (s.name != name) continue;
    bool match = true;
    for (const auto& [k, v] : labels) {
      auto it = s.labels.find(k);
      match = match && it != s.labels.end() && it->second == v;
    }
    if (match) return s.value;
  }
  return std::nan("");
}

TEST(ServiceMetricsTest, EndpointReportsFramesStagesSessionsAndNoIds) {
  const Sequence& seq = AirlockRun();
  TempDir dir;
  ServerProcess server(dir.path() / "data", {"--metrics-address", "127.0.0.1:0", "--max-queued-tasks", "64"});
  ASSERT_TRUE(server.Start());
  std::smatch m;
  const std::string log = server.Log();
  static const std::regex kMetricsPort("\"metrics_port\":([0-9]+)");
  ASSERT_TRUE(std::regex_search(log, m, kMetricsPort)) << log;
  const int metrics_port = std::stoi(m[1]);
  ASSERT_GT(metrics_port, 0) << log;

  // Before any frame: the families exist, counters at zero.
  {
    const std::string response = HttpGet(metrics_port, "/metrics");
    ASSERT_NE(response.find(" 200 "), std::string::npos) << response.substr(0, 200);
    const std::vector<Sample> samples = ParseExposition(response.substr(response.find("\r\n\r\n") + 4));
    EXPECT_EQ(Value(samples, "ulysse_frames_total", {{"status", "ok"}}), 0);
    EXPECT_EQ(Value(samples, "ulysse_active_sessions"), 0);
  }

  Client client(server.Options());
  v1::Model model;
  ASSERT_TRUE(client.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok());
  const std::string session_id = "robot-metrics-7f3a";
  v1::Session session;
  ASSERT_TRUE(client.CreateSession(SessionFor(seq, session_id, model.model_id()), &session).ok());

  const int n = 4;
  auto stream = client.OpenRobotStream();
  for (int i = 0; i < n; ++i) ASSERT_TRUE(stream->Send(FrameOf(seq, session_id, i, i)));
  std::map<std::string, int> by_status;
  for (int i = 0; i < n; ++i) {
    v1::Localization r;
    ASSERT_TRUE(stream->Next(&r, std::chrono::seconds(30))) << "frame " << i << " unanswered";
    ASSERT_FALSE(r.has_error()) << r.error().message();
    const char* status = r.status() == v1::TRACK_STATUS_OK         ? "ok"
                         : r.status() == v1::TRACK_STATUS_DEGRADED ? "degraded"
                                                                   : "lost";
    ++by_status[status];
  }
  // A frame of an unknown session: refused, counted as an error by code,
  // and its session id must not become a label either.
  const std::string unknown_id = "robot-unknown-91c2";
  v1::Localization refused;
  const grpc::Status refusal = client.LocalizeFrame(FrameOf(seq, unknown_id, 0, 0), &refused);
  ASSERT_FALSE(refusal.ok());

  const std::string response = HttpGet(metrics_port, "/metrics");
  ASSERT_NE(response.find(" 200 "), std::string::npos) << response.substr(0, 200);
  const size_t body_at = response.find("\r\n\r\n");
  ASSERT_NE(body_at, std::string::npos);
  const std::string body = response.substr(body_at + 4);
  const std::vector<Sample> samples = ParseExposition(body);
  ASSERT_FALSE(samples.empty()) << body;

  // Frames by status: exactly what the client was answered.
  double frames = 0;
  for (const char* status : {"ok", "degraded", "lost"}) {
    const double v = Value(samples, "ulysse_frames_total", {{"status", status}});
    ASSERT_FALSE(std::isnan(v)) << "ulysse_frames_total{status=\"" << status << "\"} missing\n" << body;
    EXPECT_EQ(v, by_status[status]) << status;
    frames += v;
  }
  EXPECT_EQ(frames, n);
  EXPECT_EQ(Value(samples, "ulysse_frames_replayed_total"), 0);
  EXPECT_EQ(refusal.error_code(), grpc::StatusCode::NOT_FOUND) << refusal.error_message();
  EXPECT_EQ(Value(samples, "ulysse_errors_total", {{"rpc", "LocalizeFrame"}, {"code", "NOT_FOUND"}}), 1) << body;

  // Stage histograms: one observation per processed frame, cumulative
  // buckets non-decreasing up to +Inf == count, total at least each stage.
  double total_sum = 0;
  for (const char* stage : {"queue", "decode", "track", "persist", "total"}) {
    const double count = Value(samples, "ulysse_stage_seconds_count", {{"stage", stage}});
    const double sum = Value(samples, "ulysse_stage_seconds_sum", {{"stage", stage}});
    EXPECT_EQ(count, n) << stage;
    EXPECT_GE(sum, 0) << stage;
    EXPECT_LT(sum, 60.0 * n) << stage;
    double previous = 0, inf = -1;
    int buckets = 0;
    for (const Sample& s : samples) {
      if (s.name != "ulysse_stage_seconds_bucket" || s.labels.at("stage") != stage) continue;
      ++buckets;
      EXPECT_GE(s.value, previous) << stage << " le=" << s.labels.at("le");
      previous = s.value;
      if (s.labels.at("le") == "+Inf") inf = s.value;
    }
    EXPECT_GE(buckets, 2) << stage;
    EXPECT_EQ(inf, count) << stage;
    if (std::string(stage) == "total") total_sum = sum;
  }
  // Tracking is real work on 640x480-class images: it takes some time, and
  // the end-to-end total includes it.
  const double track_sum = Value(samples, "ulysse_stage_seconds_sum", {{"stage", "track"}});
  EXPECT_GT(track_sum, 0);
  EXPECT_GE(total_sum, track_sum);

  // Gauges: one session loaded, one stream open, nothing waiting.
  EXPECT_EQ(Value(samples, "ulysse_active_sessions"), 1) << body;
  EXPECT_EQ(Value(samples, "ulysse_active_streams"), 1) << body;
  const double queue = Value(samples, "ulysse_queue_depth");
  ASSERT_FALSE(std::isnan(queue)) << body;
  EXPECT_GE(queue, 0);
  EXPECT_LE(queue, 64);

  // Bounded label sets only: no id of any kind, anywhere. ("quantile" is on
  // prometheus-cpp's own exposer_request_latencies summary.)
  const std::set<std::string> allowed{"status", "stage", "le", "rpc", "code", "quantile"};
  for (const Sample& s : samples) {
    for (const auto& [k, v] : s.labels) {
      EXPECT_TRUE(allowed.count(k)) << s.name << " has label " << k << "=" << v;
    }
  }
  for (const std::string& id : {session_id, unknown_id, model.model_id(), std::string("robot-")}) {
    EXPECT_EQ(body.find(id), std::string::npos) << "'" << id << "' appears in /metrics";
  }
  EXPECT_EQ(body.find("sha256"), std::string::npos);

  stream.reset();
  EXPECT_EQ(server.Stop(), 0) << server.Log();
}

}  // namespace
}  // namespace ulysse::testing
