#include "core/tracking/tracker_config.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "core/base/error.h"

namespace ulysse {
namespace {

TEST(TrackerConfig, DefaultsAreThePapers) {
  const TrackerConfig c;
  EXPECT_DOUBLE_EQ(c.m3.match.max_distance_px, 100);
  EXPECT_DOUBLE_EQ(c.m3.match.max_angle_deg, 15);
  EXPECT_DOUBLE_EQ(c.m3.match.min_length_px, 30);
  EXPECT_DOUBLE_EQ(c.m3.match.max_gradient_angle_deg, 45);
  EXPECT_DOUBLE_EQ(c.m3.match.max_gradient_magnitude_ratio, 0.33);
  EXPECT_EQ(c.m3.match.candidates_per_edge, 3);
  EXPECT_DOUBLE_EQ(c.m3.bounds.rx_deg, 5);
  EXPECT_DOUBLE_EQ(c.m3.bounds.ry_deg, 20);
  EXPECT_DOUBLE_EQ(c.m3.bounds.rz_deg, 5);
  EXPECT_DOUBLE_EQ(c.m3.bounds.tx_m, 1);
  EXPECT_DOUBLE_EQ(c.m3.bounds.ty_m, 0.15);
  EXPECT_DOUBLE_EQ(c.m3.bounds.tz_m, 1);
  EXPECT_EQ(c.m4.iterations_per_round, 5);
}

TEST(TrackerConfig, OverridesNestedKeys) {
  TrackerConfig c;
  ApplyTrackerConfig(YAML::Load("m3:\n  match:\n    max_distance_px: 50\n  bounds: {ty_m: 0.3}\n"
                                "prediction: constant_velocity\nstrategy: m3\n"
                                "m4: {loss: cauchy, planar: false}\n"),
                     "test.yaml", &c);
  EXPECT_DOUBLE_EQ(c.m3.match.max_distance_px, 50);
  EXPECT_DOUBLE_EQ(c.m3.match.max_angle_deg, 15);  // untouched
  EXPECT_DOUBLE_EQ(c.m3.bounds.ty_m, 0.3);
  EXPECT_EQ(c.prediction, PredictionMode::kConstantVelocity);
  EXPECT_EQ(c.strategy, "m3");
  EXPECT_EQ(c.m4.loss, RobustLoss::kCauchy);
  EXPECT_FALSE(c.m4.planar);
}

TEST(TrackerConfig, UnknownKeyNamesKeyAndLine) {
  TrackerConfig c;
  try {
    ApplyTrackerConfig(YAML::Load("m3:\n  match:\n    max_distnce_px: 50\n"), "cfg.yaml", &c);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cfg.yaml:3"), std::string::npos) << what;
    EXPECT_NE(what.find("m3.match.max_distnce_px"), std::string::npos) << what;
  }
}

TEST(TrackerConfig, BadValuesAreErrors) {
  TrackerConfig c;
  EXPECT_THROW(ApplyTrackerConfig(YAML::Load("m3: {max_triplets: -1}"), "x", &c), Error);
  EXPECT_THROW(ApplyTrackerConfig(YAML::Load("m4: {max_angle_deg: abc}"), "x", &c), Error);
  EXPECT_THROW(ApplyTrackerConfig(YAML::Load("prediction: telepathy"), "x", &c), Error);
  EXPECT_THROW(ApplyTrackerConfig(YAML::Load("m3: 5"), "x", &c), Error);
  EXPECT_THROW(ApplyTrackerConfig(YAML::Load("m4: {check_gradient: maybe}"), "x", &c), Error);
  // A failed load leaves the config as it was.
  EXPECT_EQ(c.m3.max_triplets, TrackerConfig().m3.max_triplets);
}

TEST(TrackerConfig, YamlRoundTripKeepsEveryValue) {
  TrackerConfig c;
  c.m3.match.max_distance_px = 77.5;
  c.m4.loss = RobustLoss::kNone;
  c.prediction = PredictionMode::kStatic;
  c.detector.name = "lsd";
  c.status.min_matches_ok = 11;
  const std::string text = TrackerConfigToYaml(c);
  TrackerConfig back;
  ApplyTrackerConfig(YAML::Load(text), "roundtrip", &back);
  EXPECT_EQ(TrackerConfigToYaml(back), text);
  EXPECT_DOUBLE_EQ(back.m3.match.max_distance_px, 77.5);
  EXPECT_EQ(back.m4.loss, RobustLoss::kNone);
  EXPECT_EQ(back.prediction, PredictionMode::kStatic);
  EXPECT_EQ(back.detector.name, "lsd");
  EXPECT_EQ(back.status.min_matches_ok, 11);
}

TEST(TrackerConfig, LoadsFileAndEmptyFileKeepsDefaults) {
  const auto dir = std::filesystem::temp_directory_path() / "ulysse_tracker_config_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "a.yaml") << "m4:\n  max_distance_px: 6\n";
    std::ofstream(dir / "empty.yaml") << "";
  }
  EXPECT_DOUBLE_EQ(LoadTrackerConfig(dir / "a.yaml").m4.max_distance_px, 6);
  EXPECT_EQ(TrackerConfigToYaml(LoadTrackerConfig(dir / "empty.yaml")),
            TrackerConfigToYaml(TrackerConfig()));
  EXPECT_THROW(LoadTrackerConfig(dir / "missing.yaml"), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ulysse
