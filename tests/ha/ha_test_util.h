#pragma once
// What the `ha` tests share: a cluster with the fleet's sessions created
// through the proxy, and the accuracy of a robot against ground truth.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "tests/support/ha_cluster.h"
#include "tests/support/ha_fleet.h"

namespace ulysse::testing {

// Every result is kept (not only the last 64), so that every acknowledged
// frame can be re-read from the store and compared.
inline const std::vector<std::string> kKeepEveryResult{"--history-size", "1000000"};

inline const std::vector<v1::Image>& RawAirlockImages() {
  static const std::vector<v1::Image> images = cli::LoadFrameImages(AirlockRun(), cli::FrameImageMode::kRawGray8);
  return images;
}

// Frame k of the ping-pong airlock run for `session`, raw.
inline v1::Frame AirlockFrame(const std::string& session, int64_t k) {
  const Sequence& seq = AirlockRun();
  const size_t index = PingPongIndex(k, seq.frames.size());
  return cli::FrameFromSequence(seq, index, k, session, RawAirlockImages()[index]);
}

// Direct to one replica, bypassing the proxy, each refusal seen (not retried).
inline ClientOptions DirectTo(const ServerProcess& replica) {
  ClientOptions o = replica.Options();
  o.retry_unavailable = false;
  return o;
}

// Uploads the airlock model and creates `n` sessions robot-0.. through the proxy.
inline ::testing::AssertionResult CreateFleetSessions(HaCluster& cluster, int n) {
  const Sequence& seq = AirlockRun();
  Client admin(cluster.ProxyOptions());
  v1::Model model;
  grpc::Status s = admin.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model);
  if (!s.ok()) return ::testing::AssertionFailure() << "upload: " << s.error_message();
  for (int i = 0; i < n; ++i) {
    v1::Session session;
    s = admin.CreateSession(SessionFor(seq, "robot-" + std::to_string(i), model.model_id()), &session);
    if (!s.ok()) return ::testing::AssertionFailure() << "create robot-" << i << ": " << s.error_message();
  }
  return ::testing::AssertionSuccess();
}

// Waits (bounded) until every robot has at least `n` answers.
inline bool WaitAnswers(const std::vector<std::unique_ptr<Robot>>& robots, size_t n,
                        std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (const auto& r : robots) {
    while (r->answered() < n) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  return true;
}

// Starts the cluster and `n` robots streaming at 10 Hz through the proxy,
// each answered a few times already.
inline ::testing::AssertionResult StartFleet(HaCluster& cluster, int n, std::vector<std::unique_ptr<Robot>>* robots) {
  if (auto s = cluster.Start(); !s) return s;
  if (auto s = CreateFleetSessions(cluster, n); !s) return s;
  RobotStreamOptions options;
  // Retry quickly: the lease, not the client's backoff, should set the failover time.
  options.reconnect_max = std::chrono::milliseconds(500);
  for (int i = 0; i < n; ++i) {
    robots->push_back(std::make_unique<Robot>(cluster.ProxyOptions(), AirlockRun(), RawAirlockImages(),
                                              "robot-" + std::to_string(i)));
    robots->back()->Start(10, options);
  }
  if (!WaitAnswers(*robots, 5)) return ::testing::AssertionFailure() << "the fleet got no answers: " << cluster.Tails();
  return ::testing::AssertionSuccess();
}

struct Accuracy {
  int64_t results = 0, scored = 0, lost = 0;
  double mean_error_m = 0;
};
inline Accuracy AccuracyOf(const Robot& robot) {
  const Sequence& seq = AirlockRun();
  Accuracy a;
  double sum = 0;
  for (const Robot::Answer& answer : robot.answers()) {
    const v1::Localization& r = answer.result;
    if (r.has_error()) continue;
    ++a.results;
    if (r.status() == v1::TRACK_STATUS_LOST) ++a.lost;
    const size_t index = PingPongIndex(r.sequence(), seq.frames.size());
    if (auto truth = cli::GroundTruthAt(seq, seq.frames[index].timestamp)) {
      sum += PositionDistance(cli::ToRigid(r.world_from_cam()), *truth);
      ++a.scored;
    }
  }
  a.mean_error_m = a.scored ? sum / a.scored : 0;
  return a;
}

// The checks every `ha` test ends with: each robot got an answer for every
// frame it sent, none an error (refusals are retried by RobotStream, never
// delivered), every answer is the committed one, the track held.
inline void ExpectFleetIntact(const std::vector<std::unique_ptr<Robot>>& robots, StoreReader& store) {
  for (const auto& robot : robots) {
    const auto answers = robot->answers();
    EXPECT_EQ(static_cast<int64_t>(answers.size()), robot->sent()) << robot->session();
    EXPECT_TRUE(robot->status().ok()) << robot->session() << ": " << robot->status().error_message();
    for (const auto& a : answers) {
      EXPECT_FALSE(a.result.has_error()) << robot->session() << " frame " << a.result.sequence() << ": "
                                         << a.result.error().message();
    }
    for (const std::string& problem : CheckAgainstStore(*robot, store.Results(robot->session()))) {
      ADD_FAILURE() << problem;
    }
    const Accuracy accuracy = AccuracyOf(*robot);
    EXPECT_GT(accuracy.scored, 0) << robot->session();
    EXPECT_EQ(accuracy.lost, 0) << robot->session();
    EXPECT_LT(accuracy.mean_error_m, 0.03) << robot->session();
  }
}

}  // namespace ulysse::testing
