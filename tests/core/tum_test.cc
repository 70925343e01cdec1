#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

#include "core/base/error.h"
#include "core/io/sequence.h"
#include "tests/support/scratch_dir_test.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class TumTest : public testing::ScratchDirTest {
 protected:
  std::string ReadError(const std::string& text) {
    return ErrorOf("bad.txt", text, [](const fs::path& p) { ReadTum(p); });
  }
  std::string Where(int line) const { return ScratchDirTest::Where("bad.txt", line); }
};

TEST_F(TumTest, WriteReadRoundTripIsBitExact) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<StampedPose> poses;
  for (int i = 0; i < 200; ++i) {
    StampedPose p;
    p.timestamp = 1403636579.763555527 + i / 30.0;  // unix time: needs all 17 digits
    p.pose = Rigid3(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized(),
                    Vector3(u(rng) * 100, u(rng) * 1e-7, u(rng)));
    poses.push_back(p);
  }
  const fs::path path = dir_ / "traj.txt";
  WriteTum(poses, path);
  const std::vector<StampedPose> back = ReadTum(path);
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].timestamp, poses[i].timestamp) << i;
    EXPECT_EQ(back[i].pose.translation, poses[i].pose.translation) << i;
    // Re-normalizing an already unit quaternion may move it by one ulp.
    EXPECT_LT((back[i].pose.rotation.coeffs() - poses[i].pose.rotation.coeffs()).norm(), 1e-15) << i;
  }
}

TEST_F(TumTest, WritesFullPrecisionText) {
  StampedPose p;
  p.timestamp = 0.1;
  p.pose = Rigid3(Eigen::Quaterniond::Identity(), Vector3(1.0 / 3.0, 0, -2));
  WriteTum({p}, dir_ / "one.txt");
  std::ifstream in(dir_ / "one.txt");
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  EXPECT_EQ(header.front(), '#');
  EXPECT_EQ(line, "0.1 0.3333333333333333 0 -2 0 0 0 1");
}

TEST_F(TumTest, CommentsBlankLinesAndOrder) {
  const auto poses = ReadTum(Write("c.txt",
                                   "# timestamp tx ty tz qx qy qz qw\n"
                                   "\n"
                                   "1.5 1 2 3 0 0 0 1   # identity rotation\n"
                                   "   # indented comment\r\n"
                                   "2.5\t-1 -2 -3 0 0 1 0\r\n"
                                   "3.5 0 0 0 0 0 0 2\n"));  // not unit: normalized
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0].timestamp, 1.5);
  EXPECT_EQ(poses[0].pose.translation, Vector3(1, 2, 3));
  EXPECT_EQ(poses[1].timestamp, 2.5);
  EXPECT_EQ(poses[1].pose.translation, Vector3(-1, -2, -3));
  // Order x y z w: "0 0 1 0" is a half turn about z.
  EXPECT_NEAR((poses[1].pose.RotationMatrix() * Vector3::UnitX() - Vector3(-1, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(poses[2].pose.rotation.norm(), 1, 1e-15);
  EXPECT_EQ(poses[2].pose.rotation.w(), 1);
}

TEST_F(TumTest, MalformedLinesSayFileLineAndWhat) {
  EXPECT_THAT(ReadError("# h\n1 2 3 4 5 6 7\n"), HasSubstr(Where(2) + "expected 8 numbers"));
  EXPECT_THAT(ReadError("1 2 3 4 5 6 7 8 9\n"), HasSubstr(Where(1) + "expected 8 numbers"));
  EXPECT_THAT(ReadError("1 0 0 0 0 0 0 1\n\n2 0 0 x 0 0 0 1\n"),
              HasSubstr(Where(3) + "expected a finite number in field 4, got 'x'"));
  EXPECT_THAT(ReadError("1 0 0 0 0 0 0 1\n2 0 nan 0 0 0 0 1\n"),
              HasSubstr(Where(2) + "expected a finite number in field 3, got 'nan'"));
  EXPECT_THAT(ReadError("1 0 0 0 0 0 0 1e999\n"), HasSubstr(Where(1) + "expected a finite number in field 8"));
  EXPECT_THAT(ReadError("1 0 0 0 0 0 0 0\n"), HasSubstr(Where(1) + "quaternion (qx qy qz qw) has zero norm"));
  EXPECT_THAT(ReadError("1 0 0 0 0 0 0 1x\n"), HasSubstr(Where(1) + "expected a finite number in field 8, got '1x'"));
  EXPECT_THROW(ReadTum(dir_ / "absent.txt"), Error);
}

TEST_F(TumTest, EmptyFileIsAnEmptyTrajectory) {
  EXPECT_TRUE(ReadTum(Write("e.txt", "# nothing yet\n")).empty());
}

TEST(FindNearestPose, TakesTheNearestStampWithinTheTolerance) {
  std::vector<StampedPose> poses(3);
  poses[0].timestamp = 1.0;
  poses[1].timestamp = 1.0015;  // out of order, as files may be
  poses[2].timestamp = 0.9996;
  EXPECT_EQ(FindNearestPose(poses, 1.0), &poses[0]);
  EXPECT_EQ(FindNearestPose(poses, 0.9995), &poses[2]);
  EXPECT_EQ(FindNearestPose(poses, 1.0012), &poses[1]);
  EXPECT_EQ(FindNearestPose(poses, 1.0030), nullptr);                // 1.5 ms from the nearest
  EXPECT_EQ(FindNearestPose(poses, 1.0030, 0.002), &poses[1]);        // a wider tolerance
  EXPECT_EQ(FindNearestPose({}, 1.0), nullptr);
}

}  // namespace
}  // namespace ulysse
