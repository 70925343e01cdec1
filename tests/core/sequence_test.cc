#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

#include "core/base/error.h"
#include "core/io/sequence.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char* kCamera = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
)";

// A 0.165 x 0.068 x 0.08 box: edges 0-1, 1-2, 2-3, 3-0 among others; 0-2 is a diagonal.
const char* kModel = R"(V1
# 3D Points
8
0     0      0
0     0     -0.08
0.165 0     -0.08
0.165 0      0
0.165 0.068  0
0.165 0.068 -0.08
0     0.068 -0.08
0     0.068  0
# 3D Lines
0
# Faces from 3D lines
0
# Faces from 3D points
6
4 0 1 2 3
4 1 6 5 2
4 4 5 6 7
4 0 3 4 7
4 5 4 3 2
4 0 7 6 1
# 3D cylinders
0
# 3D circles
0
)";

// Line numbers matter: the malformed cases replace one line of these.
const std::vector<std::string> kManifest = {
    "# test sequence",                                // 1
    "camera: calib/camera.yaml",                      // 2
    "model: model/box.cao",                           // 3
    "frames: lists/frames.txt",                       // 4
    "groundtruth: gt.txt",                            // 5
    "odometry: odom.txt",                             // 6
    "motion: planar  # on the floor",                 // 7
    "up: [0, 0, 2]",                                  // 8
    "initial_pose: [0.1, 0.2, 0.3, 0, 0, 0, 2]",      // 9 (normalized on reading)
    "initial_correspondences: init.yaml",             // 10
    "notes: recorded on a Tuesday",                   // 11
};

const std::vector<std::string> kFrames = {
    "# timestamp path (relative to the sequence directory)",  // 1
    "0.0 images/0001.png",                                    // 2
    "0.5 images/0002.png   # trailing comment",               // 3
    "",                                                       // 4
    "1.0 images/0003.png",                                    // 5
};

const std::vector<std::string> kInit = {
    "# manual picks",                                          // 1
    "correspondences:",                                        // 2
    "  - {edge: [0, 1], segment: [10, 20, 30, 40]}",           // 3
    "  - edge: [2, 1]",                                        // 4
    "    segment: [30.5, 40, 100, 41]",                        // 5
    "  - {edge: [3, 0], segment: [5, 5, 6, 90]}  # comment",   // 6
};

const char* kGroundTruth =
    "# timestamp tx ty tz qx qy qz qw\n"
    "0.0 0.1 0.2 0.3 0 0 0 1\n"
    "0.5 0.2 0.2 0.3 0 0 0 1\n"
    "1.0 0.3 0.2 0.3 0 0 0 1\n";

const char* kOdometry =
    "0.0 5 5 5 0 0 0 1\n"
    "0.5 5.1 5 5 0 0 0 1\n"
    "1.0 5.2 5 5 0 0 0 1\n";

using Edits = std::map<int, std::string>;  // 1-based line -> replacement

class SequenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ulysse_sequence_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    for (const char* sub : {"calib", "model", "lists", "images"}) fs::create_directories(dir_ / sub);
    Write("calib/camera.yaml", kCamera);
    Write("model/box.cao", kModel);
    Write("gt.txt", kGroundTruth);
    Write("odom.txt", kOdometry);
    for (const char* image : {"0001.png", "0002.png", "0003.png"}) Write(fs::path("images") / image, "");
    WriteLines("sequence.yaml", kManifest);
    WriteLines("lists/frames.txt", kFrames);
    WriteLines("init.yaml", kInit);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Write(const fs::path& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  void WriteLines(const fs::path& name, std::vector<std::string> lines, const Edits& edits = {}) {
    for (const auto& [line, text] : edits) {
      if (line > static_cast<int>(lines.size())) lines.resize(line);
      lines[line - 1] = text;
    }
    std::ostringstream out;
    for (const std::string& l : lines) out << l << "\n";
    Write(name, out.str());
  }
  std::string LoadError() {
    try {
      LoadSequence(dir_);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::string Where(const std::string& file, int line) const {
    return (dir_ / file).string() + ":" + std::to_string(line) + ": ";
  }

  fs::path dir_;
};

TEST_F(SequenceTest, LoadsEveryPart) {
  const Sequence s = LoadSequence(dir_);
  EXPECT_EQ(s.directory, dir_);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.fx, 500);
  EXPECT_EQ(s.model_path, dir_ / "model/box.cao");
  EXPECT_EQ(s.model.vertices.size(), 8u);
  EXPECT_EQ(s.model.edges.size(), 12u);

  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_EQ(s.frames[0].timestamp, 0.0);
  EXPECT_EQ(s.frames[1].timestamp, 0.5);
  EXPECT_EQ(s.frames[2].timestamp, 1.0);
  // Frame paths are relative to the sequence directory, not to lists/.
  EXPECT_EQ(s.frames[1].path, dir_ / "images/0002.png");
  EXPECT_TRUE(s.frames[1].path.is_absolute());

  ASSERT_EQ(s.groundtruth.size(), 3u);
  EXPECT_EQ(s.groundtruth[2].pose.translation, Vector3(0.3, 0.2, 0.3));
  ASSERT_EQ(s.odometry.size(), 3u);
  EXPECT_EQ(s.odometry[1].pose.translation, Vector3(5.1, 5, 5));

  EXPECT_EQ(s.motion, MotionModel::kPlanar);
  EXPECT_EQ(s.up, Vector3(0, 0, 1));
  ASSERT_TRUE(s.initial_world_from_cam.has_value());
  EXPECT_EQ(s.initial_world_from_cam->translation, Vector3(0.1, 0.2, 0.3));
  EXPECT_EQ(s.initial_world_from_cam->rotation.w(), 1);

  ASSERT_EQ(s.initial_correspondences.size(), 3u);
  EXPECT_EQ(s.initial_correspondences[1].point_i, 2);
  EXPECT_EQ(s.initial_correspondences[1].point_j, 1);
  EXPECT_EQ(s.initial_correspondences[1].s1, Vector2(30.5, 40));
  EXPECT_EQ(s.initial_correspondences[1].s2, Vector2(100, 41));

  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr(Where("sequence.yaml", 11) + "unknown key 'notes' ignored"));
}

TEST_F(SequenceTest, ManifestPathAndOptionalParts) {
  // Only the required keys; the manifest named directly, under another name.
  WriteLines("minimal.yaml", {"camera: calib/camera.yaml", "model: model/box.cao",
                              "frames: lists/frames.txt", "motion: free",
                              "initial_pose: [0, 0, 0, 0, 0, 0, 1]"});
  const Sequence s = LoadSequence(dir_ / "minimal.yaml");
  EXPECT_EQ(s.motion, MotionModel::kFree);
  EXPECT_TRUE(s.groundtruth.empty());
  EXPECT_TRUE(s.odometry.empty());
  EXPECT_TRUE(s.initial_correspondences.empty());
  EXPECT_EQ(s.up, Vector3::UnitY());
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.frames.size(), 3u);
}

TEST_F(SequenceTest, NoFirstPoseIsAllowedAndTheCameraMountIsRead) {
  // Global localization needs neither initial_pose nor correspondences.
  WriteLines("sequence.yaml", {"camera: calib/camera.yaml", "model: model/box.cao",
                               "frames: lists/frames.txt",
                               "robot_from_cam: [0, 1.2, 0, 0.0261769, 0, 0, 0.9996573]"});
  const Sequence s = LoadSequence(dir_);
  EXPECT_FALSE(s.initial_world_from_cam.has_value());
  EXPECT_TRUE(s.initial_correspondences.empty());
  ASSERT_TRUE(s.robot_from_cam.has_value());
  EXPECT_NEAR(s.robot_from_cam->translation.y(), 1.2, 1e-12);
  EXPECT_NEAR(Rad2Deg(2 * std::asin(s.robot_from_cam->rotation.x())), 3.0, 1e-4);
  EXPECT_TRUE(s.warnings.empty());
}

TEST_F(SequenceTest, AbsolutePathsAreKept) {
  WriteLines("sequence.yaml", kManifest, {{2, "camera: " + (dir_ / "calib/camera.yaml").string()}});
  EXPECT_EQ(LoadSequence(dir_).camera.fx, 500);
}

TEST_F(SequenceTest, WarnsWhenGroundTruthMissesFrames) {
  Write("gt.txt", "0.0 0.1 0.2 0.3 0 0 0 1\n");
  const Sequence s = LoadSequence(dir_);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_THAT(s.warnings[1], HasSubstr(Where("sequence.yaml", 5) + "2 of 3 frames have no ground-truth pose"));
}

struct ManifestCase {
  Edits edits;
  int line;
  std::string message;
};

TEST_F(SequenceTest, MalformedManifests) {
  const std::vector<ManifestCase> cases = {
      {{{2, ""}}, 3, "missing key 'camera'"},  // reported at the map, whose first key is line 3
      {{{3, "model:"}}, 2, "missing key 'model'"},
      {{{4, "# frames: lists/frames.txt"}}, 2, "missing key 'frames'"},
      {{{7, "motion: walking"}}, 7, "'motion' must be planar or free, got 'walking'"},
      {{{8, "up: [0, 0, 0]"}}, 8, "'up' must be a non-zero vector"},
      {{{8, "up: [0, 1]"}}, 8, "'up' must have 3 numbers, got 2"},
      {{{9, "initial_pose: [0.1, 0.2, 0.3, 0, 0, 0, 0]"}}, 9, "'initial_pose' quaternion has zero norm"},
      {{{9, "initial_pose: [0.1, 0.2, 0.3, 0, 0, .nan, 1]"}}, 9, "'initial_pose [tx, ty, tz, qx, qy, qz, qw]' must be finite"},
      {{{9, "initial_pose: [0.1, 0.2, 0.3, 0, 0, 1]"}}, 9, "'initial_pose [tx, ty, tz, qx, qy, qz, qw]' must have 7 numbers, got 6"},
      {{{9, "robot_from_cam: [0, 1.2, 0, 0, 0, 0]"}}, 9, "'robot_from_cam [tx, ty, tz, qx, qy, qz, qw]' must have 7 numbers, got 6"},
      {{{2, "camera: calib/missing.yaml"}}, 2, "no such file calib/missing.yaml (camera)"},
      {{{5, "groundtruth: [gt.txt]"}}, 5, "'groundtruth' must be a string"},
      {{{7, "motion: [planar"}}, 8, "invalid YAML"},
  };
  for (const ManifestCase& c : cases) {
    WriteLines("sequence.yaml", kManifest, c.edits);
    const std::string e = LoadError();
    EXPECT_THAT(e, HasSubstr(Where("sequence.yaml", c.line) + c.message)) << c.edits.begin()->second;
  }
}

struct FileCase {
  std::string file;  // relative to the sequence directory
  std::vector<std::string> lines;
  Edits edits;
  std::string where_file;  // the file the error names
  int line;
  std::string message;
};

TEST_F(SequenceTest, MalformedFilesNamedByTheManifest) {
  const std::vector<FileCase> cases = {
      {"lists/frames.txt", kFrames, {{5, "1.0 images/0012.png"}}, "lists/frames.txt", 5,
       "no such image images/0012.png"},
      {"lists/frames.txt", kFrames, {{5, "0.4 images/0003.png"}}, "lists/frames.txt", 5,
       "timestamps must increase: 0.4 follows 0.5"},
      {"lists/frames.txt", kFrames, {{3, "0.0 images/0002.png"}}, "lists/frames.txt", 3,
       "timestamps must increase"},
      {"lists/frames.txt", kFrames, {{3, "nan images/0002.png"}}, "lists/frames.txt", 3,
       "expected a finite timestamp, got 'nan'"},
      {"lists/frames.txt", kFrames, {{3, "0.5"}}, "lists/frames.txt", 3, "expected \"timestamp path\""},
      {"init.yaml", kInit, {{3, "  - {edge: [0, 2], segment: [10, 20, 30, 40]}"}}, "init.yaml", 3,
       "edge [0, 2] is not an edge of the model box.cao"},
      {"init.yaml", kInit, {{4, "  - edge: [1, 9]"}}, "init.yaml", 4,
       "edge [1, 9]: the model has 8 points"},
      {"init.yaml", kInit, {{4, "  - edge: [1, 1]"}}, "init.yaml", 4,
       "'edge' must be two distinct non-negative point indices"},
      {"init.yaml", kInit, {{4, "  - edge: [1, 2, 3]"}}, "init.yaml", 4, "'edge' must be two .cao point indices"},
      {"init.yaml", kInit, {{5, "    segment: [30.5, 40, 100]"}}, "init.yaml", 5,
       "'segment' must have 4 numbers, got 3"},
      {"init.yaml", kInit, {{5, "    segment: [30.5, 40, 30.5, 40]"}}, "init.yaml", 5, "'segment' has zero length"},
      {"init.yaml", kInit, {{3, "  - {segment: [10, 20, 30, 40]}"}}, "init.yaml", 3, "missing key 'edge'"},
      {"init.yaml", kInit, {{2, "corespondences:"}}, "init.yaml", 2, "missing key 'correspondences'"},
      {"calib/camera.yaml", {"image_width: 640", "image_height: 480"}, {}, "calib/camera.yaml", 1,
       "missing key 'camera_matrix'"},
  };
  for (const FileCase& c : cases) {
    SetUp();  // restore every file
    WriteLines(c.file, c.lines, c.edits);
    const std::string e = LoadError();
    EXPECT_THAT(e, HasSubstr(Where(c.where_file, c.line) + c.message)) << c.file << ": " << c.message;
  }
  // A bad TUM line names the TUM file.
  SetUp();
  Write("odom.txt", "0.0 5 5 5 0 0 0 1\n0.5 5 5 5 0 0 0\n");
  EXPECT_THAT(LoadError(), HasSubstr(Where("odom.txt", 2) + "expected 8 numbers"));
  // A malformed model names the model file.
  SetUp();
  Write("model/box.cao", "V2\n");
  EXPECT_THAT(LoadError(), HasSubstr((dir_ / "model/box.cao").string() + ":1:"));
}

TEST_F(SequenceTest, NoSuchSequence) {
  try {
    LoadSequence(dir_ / "nowhere");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("nowhere"));
    EXPECT_THAT(e.what(), HasSubstr("no such sequence"));
  }
}

TEST_F(SequenceTest, FrameListDefaultsToItsOwnDirectory) {
  fs::create_directories(dir_ / "lists/images");
  Write("lists/images/a.png", "");
  Write("lists/own.txt", "3 images/a.png\n");
  const std::vector<FrameRef> frames = ReadFrameList(dir_ / "lists/own.txt");
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].path, dir_ / "lists/images/a.png");
  // The same list against the sequence directory has no such image.
  EXPECT_THROW(ReadFrameList(dir_ / "lists/own.txt", dir_), Error);
}

TEST_F(SequenceTest, FramePathsMayContainSpaces) {
  Write("images/frame one.png", "");
  Write("spaced.txt", "0.25  images/frame one.png  # a comment\n");
  const std::vector<FrameRef> frames = ReadFrameList(dir_ / "spaced.txt");
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].timestamp, 0.25);
  EXPECT_EQ(frames[0].path, dir_ / "images/frame one.png");
}

TEST_F(SequenceTest, CorrespondencesRoundTrip) {
  const std::vector<Correspondence> in = {{0, 1, Vector2(10.125, 20), Vector2(1.0 / 3.0, 40)},
                                          {7, 3, Vector2(-5, 1e-7), Vector2(639.999, 479.5)}};
  WriteCorrespondences(in, dir_ / "out.yaml");
  const std::vector<Correspondence> back = ReadCorrespondences(dir_ / "out.yaml");
  ASSERT_EQ(back.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(back[i].point_i, in[i].point_i);
    EXPECT_EQ(back[i].point_j, in[i].point_j);
    EXPECT_EQ(back[i].s1, in[i].s1);
    EXPECT_EQ(back[i].s2, in[i].s2);
  }
  WriteCorrespondences({}, dir_ / "empty.yaml");
  EXPECT_TRUE(ReadCorrespondences(dir_ / "empty.yaml").empty());
}

}  // namespace
}  // namespace ulysse
