#pragma once
// One robot's tracker: model, camera, configuration and the state carried from
// one step to the next. Step(image, odometry) predicts the pose, matches model
// edges to image segments (M3 and/or M4), refines the pose (M2), and decides
// from the integrity figures whether the pose is OK (docs/architecture.md,
// "Integrity"). It finds itself again by global localization when it is lost
// or when its estimates keep failing the checks.
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/detection_mask.h"
#include "core/features/detection_scratch.h"
#include "core/features/detector.h"
#include "core/features/segment.h"
#include "core/geometry/attitude.h"
#include "core/geometry/camera.h"
#include "core/io/sequence.h"
#include "core/scene/site_model.h"
#include "core/scene/structure_symmetry.h"
#include "core/tracking/motion_filter.h"
#include "core/tracking/motion_spec.h"
#include "core/tracking/relocalizer.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

// OK: the pose is within the documented bound (5 cm, 1 deg at site scale):
//     every integrity figure agrees. DEGRADED: a pose, but one figure says it
//     may be outside the bound (reason says which). LOST: no pose; the result
//     carries the last trusted pose and its age.
enum class TrackStatus { kOk, kDegraded, kLost };
const char* ToString(TrackStatus status);

struct MatchedEdge {
  int edge_id = -1;
  int point_i = -1, point_j = -1;  // the model edge's .cao point indices
  Segment segment;                 // endpoints in ideal pixels, gradient at the middle
  double residual_px = 0;          // mean endpoint distance at the final pose
  // Matched on a frame that did not pass its checks, and not held since to
  // the polarity of a match made on one that did: M4's band test does not
  // spare it at the next step (m4_matching.h).
  bool polarity_doubtful = false;
};

struct StageTimes {
  double detect_ms = 0, m3_ms = 0, m4_ms = 0, total_ms = 0;
  double integrity_ms = 0;   // the checks (rivals, filter), included in total
  double relocalize_ms = 0;  // global localization, included in total
};

// The figures that decided the status; NaN when they do not apply.
struct IntegrityFigures {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Consistency with the prediction (odometry, or constant velocity):
  // Mahalanobis distance of the estimate from the prediction, and its gate.
  double innovation_sigma = kNaN;
  double innovation_gate = kNaN;
  bool from_odometry = false;       // the prediction came from the odometry
  // One-sigma uncertainty of the pose: the image alone, and the reported
  // pose's: fused with the prediction (what OK is judged on), or, when the
  // checks refused the frame, the image's widened by the offset to the
  // belief and to an ambiguous frame's rival (StepResult::covariance too).
  double image_position_sigma_m = kNaN, image_rotation_sigma_deg = kNaN;
  double position_sigma_m = kNaN, rotation_sigma_deg = kNaN;
  double coverage = kNaN;           // matched / visible model edges
  double spread = kNaN;             // image cells reached by matches / by visible edges
  double support_px = kNaN;         // image length the matches explain
  // The best rival: its support over the estimate's, its distance, whether
  // the prediction excludes it.
  double rival_ratio = kNaN;
  double rival_distance_m = kNaN;
  double rival_angle_deg = kNaN;
  bool rival_excluded = false;
  int rivals_checked = 0;
  // Matches that are a choice between two parallel lines (HasParallelTwin),
  // and how far the pose fitted without them lies from the estimate (NaN:
  // not checked).
  int twin_matches = 0;
  double twin_shift_m = kNaN, twin_shift_deg = kNaN;
  // The farthest the pose fitted without one of the longest matches lies
  // from the estimate (NaN: not checked).
  double leave_out_shift_m = kNaN, leave_out_shift_deg = kNaN;
  // Odometry calibration (true / odometry motion).
  double odometry_scale = kNaN, odometry_rotation_scale = kNaN;
  // M4 starts tried to find this step's odometry scale, not learnt yet
  // (odometry.scale_search_steps; 0: the calibration's scale predicted it).
  int scale_search_starts = 0;
  bool fused = false;               // the estimate was accepted into the track
  int confirming = 0;               // frames still needed to confirm a relocalization
};

struct StepResult {
  TrackStatus status = TrackStatus::kLost;
  std::string reason;               // why DEGRADED or LOST; empty when OK
  // The step's pose: the image's estimate (also when the checks refused it:
  // DEGRADED, integrity.fused false); LOST: the last trusted pose.
  Rigid3 world_from_cam;
  Attitude attitude;                // of cam_from_world, the paper's parameters
  Matrix6 covariance = Matrix6::Zero();  // world_from_cam, ROS order
  std::vector<MatchedEdge> matched;
  double mean_error_px = 0;
  int segments = 0;                 // detected in the image
  // Share of the image searched for them: 1 the whole image, less when only
  // bands around the predicted edges were (TrackerConfig::bands).
  double detection_coverage = 1.0;
  int visible_edges = 0;            // model edges visible at the final pose
  int m3_candidates = 0, m3_triplets = 0, m3_solutions = 0;
  int accumulator_peak = 0;         // votes of the winning cell (0: M3 did not run)
  // "init", "prediction", "m3", "prediction+m3", "m3+prediction", "global", "odometry"
  std::string path;
  int m4_rounds = 0;
  StageTimes times;
  IntegrityFigures integrity;
  // The last pose an OK frame gave, and its age (frames; seconds when the
  // frames have timestamps). Set on every result once there is one.
  bool has_last_trusted = false;
  Rigid3 last_trusted_world_from_cam;
  long long last_trusted_age_frames = 0;
  double last_trusted_age_s = IntegrityFigures::kNaN;
  // Global localization on this frame (path "global"), or, in deferred mode,
  // the wish that the caller run it (Localizer::Relocalize).
  bool wants_relocalization = false;
  std::optional<RelocalizeResult> relocalization;
};

// The odometry's motion of one step, kept for a while so that a deferred
// relocalization of an earlier frame can be brought to the present.
struct StepMotion {
  long long step = 0;
  bool has_odometry = false;
  Rigid3 prev_robot_from_robot;
};

// One of the poses an ambiguous global localization left: tracked by the
// odometry and scored on every frame until one explains the images clearly
// better than the others (then it is adopted and confirmed like an OK one).
struct PoseCandidate {
  Rigid3 world_from_cam;
  double log_evidence = 0;  // sum over frames of log(its support / the best's)
  int frames = 0;           // frames it was scored on
  int misses = 0;           // frames in a row it explained little (dropped at 2)
  int leads = 0;            // frames on which it explained the most
  // The odometry's scales (true / odometry; translation, heading) its own
  // steps showed, while the track's calibration has not learnt them (0: none
  // yet). A candidate keeps to its scales: the odometry moves every copy of
  // the truth alike, and a copy that fits only with another scale on each
  // frame is sliding along a repetitive site.
  double translation_scale = 0;
  double rotation_scale = 0;
};

// A global localization a Step asked for in deferred mode: the frame's
// segments and the step it was; Relocalizer::Run(segments) answers it, off
// the caller's thread if it likes, and AcceptRelocalization takes the answer.
struct RelocalizationRequest {
  std::shared_ptr<const Relocalizer> relocalizer;
  std::vector<Segment> segments;
  long long step = 0;
};

// Everything a step needs from the past; what a server persists to resume a
// session after a restart.
struct LocalizerState {
  bool initialized = false;
  bool reset_pending = false;           // the next step is "init": M4 from world_from_cam
  Rigid3 world_from_cam;                // the last estimate accepted into the track
  TrackStatus status = TrackStatus::kOk;
  std::vector<MatchedEdge> matched;     // of the last accepted step, for M3's candidates and gradients
  std::optional<Rigid3> last_odom_from_robot;  // last absolute odometry seen
  Rigid3 last_motion;                   // prev_cam_from_cam of the last step (constant velocity)
  int consecutive_lost = 0;
  int coasted_frames = 0;               // DEGRADED on the odometry alone in this stretch (CoastOptions)
  bool weakly_refused = false;          // the last step refused a fit too weak to move the track, of a
                                        // belief that stood: the stretch goes on (or may start)
  long long steps = 0;
  // Integrity.
  MotionFilterState filter;             // the belief: prediction and its uncertainty
  bool previous_fused = false;          // the last step's estimate was accepted (odometry calibration)
  bool previous_passed = false;         // the last step passed every check for OK (OK needs two in a row)
  // A frame since the last OK one fitted a pose that rested on its doubtful
  // matches (solution separation): OK needs a third frame in a row that passes.
  bool separation_doubt = false;
  bool has_trusted = false;
  Rigid3 last_trusted;                  // world_from_cam of the last OK frame
  long long last_trusted_step = 0;
  double last_trusted_time = IntegrityFigures::kNaN;
  int consecutive_unfused = 0;          // frames in a row whose estimate did not join the track (LOST, refused)
  // Of those, the ones that doubt the belief (LOST, inconsistent, ambiguous, a fit that explains
  // too little of the view): they, not a precise-enough but noisy fit of most of the visible
  // edges where the belief puts them, call for a global search.
  int unfused_doubtful = 0;
  int confirm_remaining = 0;            // consistent frames still needed after a relocalization
  // After a pose chosen among ambiguous candidates: frames whose image still
  // has to tell the pose from its symmetric copies before it may be OK (the
  // odometry cannot: it moves every copy alike).
  int unverified_remaining = 0;
  // After the track took a pose from its belief while an ambiguous
  // relocalization's candidates were being told apart: frames whose image
  // still has to tell it from its symmetric copies before it may be OK (the
  // track goes on from it meanwhile).
  int doubted_remaining = 0;
  // After a global localization that told its pose from a symmetric copy
  // explaining at least half as much of that one image: frames whose image
  // still has to tell them apart before it may be OK (a partial model whose
  // missing end mimics the modelled one favours the wrong copy).
  int relocalized_doubted_remaining = 0;
  bool global_pending = false;          // no pose: localize from the image (init global)
  std::deque<StepMotion> recent_motions;  // the last steps' odometry (deferred relocalization)
  std::vector<PoseCandidate> candidates;  // an ambiguous relocalization's poses, being told apart
  // The candidates are every pose the search found to explain the image
  // about as well as the best (none left out for their number).
  bool candidates_complete = false;
  // How far the prediction was from the fused estimate lately: the largest
  // image displacement (ideal px) of a matched edge's end between the two
  // poses, each frame's the larger of its own and 0.8 times the last; NaN
  // until a fused frame followed a prediction (reset, LOST). The detection
  // bands' width is capped by it (DetectionBandOptions).
  double prediction_error_px = std::numeric_limits<double>::quiet_NaN();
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
  // No pose: the next frames localize from the image alone (global
  // localization) until one is found. `level` gives a planar robot's camera
  // height and tilt (else: the mount of SetCameraLevel, if any).
  void ResetGlobal();
  // The camera's height and tilt for planar global localization.
  void SetCameraLevel(const CameraLevel& level);

  // One frame. Bad content (empty, wrong size, NaN odometry) never throws:
  // it returns LOST or DEGRADED with a reason, and the next frame goes on.
  // `timestamp` (seconds) only dates the last trusted pose.
  StepResult Step(const cv::Mat& image, const Odometry& odometry,
                  double timestamp = IntegrityFigures::kNaN);

  // Global localization of one image; changes nothing (thread-safe with
  // respect to Step on the same object only if the caller serializes them).
  RelocalizeResult Relocalize(const cv::Mat& image) const;
  // Hands over a relocalization of the frame processed by step `at_step`
  // (StepResult of that frame: state().steps then): if OK, the next Step
  // starts from it, moved by the odometry since, and confirms it.
  void AcceptRelocalization(const RelocalizeResult& result, long long at_step);
  // Deferred mode: the request of the last Step that asked for one (its
  // StepResult::wants_relocalization), once; empty otherwise.
  std::optional<RelocalizationRequest> TakeRelocalizationRequest();

  const LocalizerState& state() const { return state_; }
  void Restore(const LocalizerState& state);
  const SiteModel& model() const { return *model_; }
  const Camera& camera() const { return camera_; }
  const TrackerConfig& config() const { return config_; }
  const MotionSpec& motion() const { return motion_; }
  const std::vector<StructureSymmetry>& symmetries() const { return symmetries_; }

 private:
  std::vector<Segment> DetectSegments(const cv::Mat& gray, DetectionScratch* scratch,
                                      const DetectionMask* mask = nullptr) const;
  // The prediction is trusted enough to search only bands around the edges
  // it puts in view: the previous frame's estimate was fused into the track
  // (not LOST, not refused by the checks), nothing to confirm or tell apart;
  // `init`: the step starts from a given pose.
  bool PredictionTrusted(bool init) const;
  // LocalizerState::prediction_error_px after a fused frame with these matches.
  double PredictionError(const Rigid3& predicted, const Rigid3& estimate,
                         const std::vector<MatchedEdge>& matched) const;
  // A track starts afresh (a given pose, an adopted relocalization): no run
  // of LOST or refused frames behind it, nothing fused, no prediction error.
  void StartTrack();
  // A pose of step `at_step` moved by the odometry of the steps since.
  Rigid3 BringToPresent(const Rigid3& world_from_cam, long long at_step) const;
  Matrix6 ResetCovariance() const;  // of a given pose (integrity.reset_*_sigma)
  std::shared_ptr<const Relocalizer> GetRelocalizer() const;

  std::shared_ptr<const SiteModel> model_;
  Camera camera_;
  TrackerConfig config_;
  MotionSpec motion_;
  LocalizerState state_;
  MotionFilter filter_;
  std::optional<CameraLevel> level_;
  std::vector<StructureSymmetry> symmetries_;
  std::shared_ptr<const SegmentDetector> detector_;  // null when the config names none known
  std::string detector_error_;
  DetectionScratch detection_scratch_;  // Step's: no image-sized allocation per frame
  DetectionMask detection_mask_;        // Step's bands
  mutable std::shared_ptr<const Relocalizer> relocalizer_;  // built on first use
  std::optional<RelocalizationRequest> pending_request_;
};

}  // namespace ulysse
