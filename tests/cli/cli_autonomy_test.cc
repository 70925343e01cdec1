// The robot finds itself through the CLI (issue 10): `ulysse simulate
// --kidnap`, then `ulysse track` recovers from the carry; `ulysse track
// --init global` starts without a pose; `ulysse localize --json` answers one
// frame. Runs the real binary and reads its JSON reports.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace {

namespace fs = std::filesystem;

int RunUlysse(const std::string& args, const fs::path& out) {
  const fs::path exe = fs::path(ULYSSE_BINARY_DIR) / "client" / "ulysse";
  const std::string cmd = exe.string() + " " + args + " >" + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class CliAutonomy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ulysse_cli_autonomy_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Simulates the built-in airlock into dir_/run; returns its directory.
  fs::path Simulate(const std::string& options) {
    const fs::path run = dir_ / "run";
    const std::string sites = (fs::path(ULYSSE_DATA_DIR) / "sites").string();
    const int code = RunUlysse("simulate --site airlock --sites-dir " + sites + " --out " + run.string() +
                                   " --quiet " + options,
                               dir_ / "simulate.log");
    EXPECT_EQ(code, 0) << Slurp(dir_ / "simulate.log");
    return run;
  }
  nlohmann::json Track(const fs::path& run, const std::string& options) {
    const fs::path report = dir_ / "report.json";
    const int code = RunUlysse("track --sequence " + run.string() + " --quiet --report " + report.string() + " " +
                                   options,
                               dir_ / "track.log");
    EXPECT_EQ(code, 0) << Slurp(dir_ / "track.log");
    return nlohmann::json::parse(Slurp(report));
  }

  fs::path dir_;
};

TEST_F(CliAutonomy, TrackRecoversFromAKidnapWithoutReportingAWrongPoseOk) {
  const fs::path run = Simulate("--frames 36 --seed 21 --kidnap 12:30");
  const nlohmann::json report = Track(run, "--init pose");
  const auto& frames = report.at("frames");
  ASSERT_EQ(frames.size(), 36u);
  int back_after = -1, ok_before = 0;
  bool ok_just_before = false;
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    const std::string status = f.at("status");
    SCOPED_TRACE("frame " + std::to_string(i + 1) + " " + status + ": " + f.at("reason").get<std::string>());
    if (status == "OK") {
      EXPECT_TRUE(f.at("success").get<bool>()) << "a wrong pose reported OK";
    }
    if (i < 12) {
      EXPECT_NE(status, "LOST");
      EXPECT_TRUE(f.at("success").get<bool>());
      ok_before += status == "OK";
    }
    if (i == 11) ok_just_before = status == "OK";
    if (i == 12) {
      EXPECT_NE(status, "OK") << "the carry went unnoticed";
    }
    if (i > 12 && back_after < 0 && status == "OK" && f.at("success").get<bool>()) back_after = int(i) - 11;
    ASSERT_TRUE(f.contains("integrity"));
  }
  EXPECT_GE(ok_before, 6) << "of 12 before the carry";
  EXPECT_TRUE(ok_just_before) << "the frame before the carry was not OK: the test shows nothing";
  ASSERT_GT(back_after, 0) << "never right again";
  EXPECT_LE(back_after, 10);
}

TEST_F(CliAutonomy, TrackStartsWithoutAPoseAndLocalizeAnswersOneFrame) {
  const fs::path run = Simulate("--frames 8 --seed 22");
  const nlohmann::json report = Track(run, "--init global");
  int ok = 0;
  for (const auto& f : report.at("frames")) {
    if (f.at("status") == "OK") {
      EXPECT_TRUE(f.at("success").get<bool>()) << "frame " << f.at("index") << ": a wrong pose reported OK";
      ++ok;
    }
  }
  EXPECT_GE(ok, 5);

  const fs::path out = dir_ / "localize.json";
  ASSERT_EQ(RunUlysse("localize --sequence " + run.string() + " --frame 4 --json", out), 0) << Slurp(out);
  const nlohmann::json answer = nlohmann::json::parse(Slurp(out));
  EXPECT_EQ(answer.at("status"), "OK") << answer.dump();
  ASSERT_EQ(answer.at("world_from_cam").size(), 7u);
  EXPECT_GE(answer.at("time_ms").get<double>(), 0.0);
  ASSERT_GE(answer.at("hypotheses").size(), 1u);
  EXPECT_TRUE(answer.at("hypotheses")[0].contains("score"));

  // K is 1-based and checked.
  EXPECT_EQ(RunUlysse("localize --sequence " + run.string() + " --frame 9 --json", out), 2);
  EXPECT_NE(Slurp(out).find("--frame"), std::string::npos) << Slurp(out);
}

}  // namespace
