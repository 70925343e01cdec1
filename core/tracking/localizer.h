#pragma once
// One robot's tracker: model, camera, configuration and the state carried from
// one step to the next. step(image, odometry) predicts the pose, matches model
// edges to image segments (M3 and/or M4) and refines the pose (M2).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/detector.h"
#include "core/features/segment.h"
#include "core/geometry/attitude.h"
#include "core/geometry/camera.h"
#include "core/io/sequence.h"
#include "core/scene/site_model.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

enum class TrackStatus { kOk, kDegraded, kLost };
const char* ToString(TrackStatus status);

// How the robot moves and carries its camera.
struct MotionSpec {
  MotionModel model = MotionModel::kPlanar;
  Vector3 up = Vector3::UnitY();  // world up axis
  Rigid3 robot_from_cam;          // camera-in-robot transform (default identity)
};

// Odometry of one frame: none, the robot's absolute pose in the (drifting)
// odometry frame, or the robot's motion since the previous frame.
struct Odometry {
  enum class Kind { kNone, kAbsolute, kRelative };
  Kind kind = Kind::kNone;
  Rigid3 pose;  // kAbsolute: odom_from_robot; kRelative: prev_robot_from_robot
  static Odometry None() { return {}; }
  static Odometry Absolute(const Rigid3& odom_from_robot) { return {Kind::kAbsolute, odom_from_robot}; }
  static Odometry Relative(const Rigid3& prev_from_cur) { return {Kind::kRelative, prev_from_cur}; }
};

struct MatchedEdge {
  int edge_id = -1;
  int point_i = -1, point_j = -1;  // the model edge's .cao point indices
  Segment segment;                 // endpoints in ideal pixels, gradient at the middle
  double residual_px = 0;          // mean endpoint distance at the final pose
};

struct StageTimes {
  double detect_ms = 0, m3_ms = 0, m4_ms = 0, total_ms = 0;
};

struct StepResult {
  TrackStatus status = TrackStatus::kLost;
  std::string reason;               // why DEGRADED or LOST; empty when OK
  Rigid3 world_from_cam;            // the step's pose (the prediction when LOST)
  Attitude attitude;                // of cam_from_world, the paper's parameters
  Matrix6 covariance = Matrix6::Zero();  // world_from_cam, ROS order
  std::vector<MatchedEdge> matched;
  double mean_error_px = 0;
  int segments = 0;                 // detected in the image
  int visible_edges = 0;            // model edges visible at the final pose
  int m3_candidates = 0, m3_triplets = 0, m3_solutions = 0;
  int accumulator_peak = 0;         // votes of the winning cell (0: M3 did not run)
  std::string path;                 // "init", "prediction", "m3", "prediction+m3"
  int m4_rounds = 0;
  StageTimes times;
};

// Everything a step needs from the past; what a server persists to resume a
// session after a restart.
struct LocalizerState {
  bool initialized = false;
  bool reset_pending = false;           // the next step is "init": M4 from world_from_cam
  Rigid3 world_from_cam;
  TrackStatus status = TrackStatus::kOk;
  std::vector<MatchedEdge> matched;     // of the last step, for M3's candidates and gradients
  std::optional<Rigid3> last_odom_from_robot;  // last absolute odometry seen
  Rigid3 last_motion;                   // prev_cam_from_cam of the last step (constant velocity)
  int consecutive_lost = 0;
  long long steps = 0;
};

class Localizer {
 public:
  Localizer(std::shared_ptr<const SiteModel> model, Camera camera, TrackerConfig config,
            MotionSpec motion);

  // An unknown detector name or an invalid camera does not throw here: every
  // Step then returns LOST with the reason (use Check() to fail early).
  // Empty when the localizer can run; otherwise what is wrong.
  std::optional<std::string> Check() const;

  // Sets the pose of the next frame (initial pose, or an operator's reset). The
  // next Step runs M4 from it without prediction and without M3.
  void Reset(const Rigid3& world_from_cam);

  // One frame. Bad content (empty, wrong size, NaN odometry) never throws:
  // it returns LOST or DEGRADED with a reason, and the next frame goes on.
  StepResult Step(const cv::Mat& image, const Odometry& odometry);

  const LocalizerState& state() const { return state_; }
  void Restore(const LocalizerState& state) { state_ = state; }
  const SiteModel& model() const { return *model_; }
  const Camera& camera() const { return camera_; }
  const TrackerConfig& config() const { return config_; }
  const MotionSpec& motion() const { return motion_; }

 private:
  std::shared_ptr<const SiteModel> model_;
  Camera camera_;
  TrackerConfig config_;
  MotionSpec motion_;
  LocalizerState state_;
  std::shared_ptr<const SegmentDetector> detector_;  // null when the config names none known
  std::string detector_error_;
};

}  // namespace ulysse
