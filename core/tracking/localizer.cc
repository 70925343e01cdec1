#include "core/tracking/localizer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "core/base/format.h"
#include "core/base/stopwatch.h"
#include "core/features/frame_segments.h"
#include "core/tracking/detection_bands.h"
#include "core/tracking/m3_search.h"
#include "core/tracking/m4_matching.h"
#include "core/tracking/m4_refine.h"
#include "core/tracking/motion_params.h"
#include "core/tracking/solution_separation.h"

namespace ulysse {

const char* ToString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kOk: return "OK";
    case TrackStatus::kDegraded: return "DEGRADED";
    case TrackStatus::kLost: return "LOST";
  }
  return "?";
}

namespace {

// Candidates of an ambiguous relocalization: those with at least this share
// of the best's score, at most this many; one is adopted when the product
// over frames of its rivals' support ratios falls under kCandidateDecision
// (over at least kCandidateMinFrames frames), and all are dropped after
// kCandidateMaxFrames without a decision.
constexpr double kCandidateShare = 0.6;
constexpr size_t kMaxCandidates = 4;
constexpr double kCandidateDecision = 0.25;
constexpr int kCandidateMinFrames = 3;
// A fused odometry step this long (or this much of a turn) teaches the
// calibration about as much as its prior holds (visual_step_noise_m 0.015,
// _deg 0.3 against the prior's sigma 0.33): the steps a scale search serves.
constexpr double kScaleTeachingStepM = 0.05;
constexpr double kScaleTeachingTurnDeg = 1.0;
// Another scale's start must explain this much more image than the calibration's.
constexpr double kScaleSearchGain = 1.1;
constexpr int kCandidateMaxFrames = 30;
// A pose chosen among candidates is OK only after this many frames in which
// no symmetric copy of it explains even half as much of the image (raw image
// support can favour the wrong copy of a nearly symmetric site: the share
// that tells the copies apart is small).
constexpr int kUnverifiedFrames = 3;
constexpr double kUnverifiedRivalRatio = 0.5;

using Clock = SteadyClock;
double MsSince(Clock::time_point t) { return MillisecondsSince(t); }

// Gray 8-bit view of any common image type; empty when the type is unusable.
cv::Mat ToGray8(const cv::Mat& image) {
  cv::Mat gray;
  if (image.empty()) return gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  } else if (image.channels() == 1) {
    gray = image;
  } else {
    return cv::Mat();
  }
  if (gray.depth() == CV_8U) return gray;
  cv::Mat out;
  if (gray.depth() == CV_16U) {
    gray.convertTo(out, CV_8U, 1.0 / 257.0);
  } else if (gray.depth() == CV_32F || gray.depth() == CV_64F) {
    cv::Mat finite;
    gray.convertTo(finite, CV_32F);
    cv::patchNaNs(finite, 0);
    finite.convertTo(out, CV_8U, 255.0);  // floats are taken as [0, 1]
  } else {
    gray.convertTo(out, CV_8U);
  }
  return out;
}

// The paper's status of an M4 outcome (matches, error) and the motion bounds.
struct BasicVerdict {
  TrackStatus status = TrackStatus::kLost;
  std::string reason;
};

BasicVerdict JudgeBasic(const M4Outcome& e, const StatusThresholds& st, bool check_bounds, const Rigid3& previous,
                        const MotionSpec& motion, const MotionBounds& bounds, double widen) {
  BasicVerdict j;
  if (!e.valid) {
    j.reason = e.failure;
    return j;
  }
  const int n = static_cast<int>(e.matches.size());
  const double err = e.summary.mean_error_px;
  if (!std::isfinite(err)) {
    j.reason = "M2 error is not finite";
    return j;
  }
  if (check_bounds) {
    std::string why;
    const MotionParams mp = DecomposeMotion(previous, e.cam_from_world.Inverse(), motion.model, motion.up);
    if (!WithinBounds(mp, bounds, widen, &why)) {
      j.reason = "motion out of bounds: " + why;
      return j;
    }
  }
  if (n < st.min_matches_tracked || err > st.max_error_tracked_px) {
    j.reason = std::to_string(n) + " matches, mean error " + Format("%.2f px", err) +
               (err > st.max_error_tracked_px ? Format(" > %.2f", st.max_error_tracked_px)
                                              : " (need " + std::to_string(st.min_matches_tracked) + " matches)");
    return j;
  }
  // "Few" matches: below min_matches_ok, unless most visible edges matched
  // (a small object shows few edges at all).
  const bool few =
      n < st.min_matches_ok && (n < st.min_matched_fraction_ok * e.visible || n < st.min_matches_ok_small);
  if (few || err > st.max_error_ok_px) {
    j.status = TrackStatus::kDegraded;
    j.reason = std::to_string(n) + " matches of " + std::to_string(e.visible) + " visible edges, mean error " +
               Format("%.2f px", err) +
               (err > st.max_error_ok_px ? Format(" > %.2f", st.max_error_ok_px) : std::string(""));
    return j;
  }
  j.status = TrackStatus::kOk;
  return j;
}

int Rank(TrackStatus s) { return s == TrackStatus::kOk ? 2 : s == TrackStatus::kDegraded ? 1 : 0; }

// The image's covariance of an outcome, its residual noise taken as at least `floor_px`.
Matrix6 ImageCovariance(const M4Outcome& e, double floor_px) {
  if (!e.summary.covariance_valid) return Matrix6::Identity() * 1e6;
  const double sigma = std::max(floor_px, 1.25 * e.summary.mean_error_px);
  return e.summary.covariance_unit_px * (sigma * sigma);
}

// The covariance of a pose the frame could not tell from others: `cov`,
// widened by how far each pose it was weighed against lies from it (a refused
// frame's belief and rival; the copies a pose under test is not yet told
// from). One of them is wrong and the frame does not say which, so the
// reported pose is as uncertain as their disagreement: along each offset
// (world-frame perturbations, as M2's covariance).
Matrix6 WidenedTowards(const Matrix6& cov_in, const Rigid3& estimate, const std::vector<Rigid3>& weighed) {
  Matrix6 cov = cov_in;
  for (const Rigid3& other : weighed) {
    const Vector6 offset = WorldPerturbation(estimate, other);
    cov.block<3, 3>(0, 0) += offset.head<3>() * offset.head<3>().transpose();
    cov.block<3, 3>(3, 3) += offset.tail<3>() * offset.tail<3>().transpose();
  }
  return cov;
}

// Whether a candidate's fit shows a place as an OK pose must: the error of
// its matches and the share of the visible edges they are. Candidates of a
// global search are weighed against each other, and all of them can be wrong
// where the view is poor or the truth was not found; the one that leads them
// must also fit the image on its own.
bool FitsAsOk(double mean_error_px, double coverage, const TrackerConfig& config) {
  return mean_error_px <= config.status.max_error_ok_px && coverage >= config.integrity.min_coverage_ok;
}

// The odometry scales a search tries: `steps` over the filter's range where
// searched, else the calibration's alone.
std::vector<double> ScalesTried(bool searched, double calibrated, const MotionFilter& filter, int steps) {
  if (!searched || steps < 2) return {calibrated};
  const auto [lo, hi] = filter.ScaleRange();
  std::vector<double> v;
  for (int i = 0; i < steps; ++i) v.push_back(lo + (hi - lo) * i / (steps - 1));
  return v;
}

bool Distinct(const Rigid3& a, const Rigid3& b, double distance_m, double angle_deg) {
  return PositionDistance(a, b) > distance_m || RotationDistanceDeg(a, b) > angle_deg;
}

void AddReason(std::string* reasons, const std::string& r) {
  if (r.empty()) return;
  *reasons += (reasons->empty() ? "" : "; ") + r;
}

}  // namespace

Localizer::Localizer(std::shared_ptr<const SiteModel> model, Camera camera, TrackerConfig config,
                     MotionSpec motion)
    : model_(std::move(model)), camera_(camera), config_(std::move(config)), motion_(motion),
      filter_(motion.model, motion.up, config_.odometry, config_.constant_velocity) {
  std::string error;
  std::unique_ptr<SegmentDetector> detector = MakeDetector(config_.detector, &error);
  if (detector) {
    detector_ = std::move(detector);
  } else {
    detector_error_ = error.empty() ? "unknown detector '" + config_.detector.name + "'" : error;
  }
  if (model_) {
    StructureSymmetryOptions so;
    so.planar = motion_.model == MotionModel::kPlanar;
    so.up = motion_.up;
    symmetries_ = FindStructureSymmetries(*model_, so);
  }
  state_.filter = filter_.state();
}

std::optional<std::string> Localizer::Check() const {
  if (!model_) return std::string("no model");
  if (auto why = camera_.Validate()) return "camera: " + *why;
  if (!detector_) return detector_error_;
  return std::nullopt;
}

void Localizer::Restore(const LocalizerState& state) {
  state_ = state;
  // A state saved without the filter (older servers): it restarts from the
  // last pose, as after a reset, with an uncalibrated odometry.
  if (!(state_.filter.translation_information > 0) || !(state_.filter.rotation_information > 0)) {
    const MotionFilter fresh(motion_.model, motion_.up, config_.odometry, config_.constant_velocity);
    state_.filter = fresh.state();
  }
  filter_.Restore(state_.filter);
  if (state_.initialized && !state_.global_pending && !state_.filter.valid) {
    filter_.Reset(state_.world_from_cam, ResetCovariance());
    state_.filter = filter_.state();
  }
}

void Localizer::Reset(const Rigid3& world_from_cam) {
  state_.initialized = world_from_cam.IsFinite();
  state_.reset_pending = true;
  state_.world_from_cam = world_from_cam;
  state_.status = TrackStatus::kOk;
  state_.last_odom_from_robot.reset();
  state_.confirm_remaining = 0;
  state_.unverified_remaining = 0;
  state_.doubted_remaining = 0;
  state_.relocalized_doubted_remaining = 0;
  StartTrack();
  filter_.Reset(world_from_cam, ResetCovariance());
  state_.filter = filter_.state();
}

Matrix6 Localizer::ResetCovariance() const {
  const double sp = config_.integrity.reset_position_sigma_m;
  const double sr = Deg2Rad(config_.integrity.reset_rotation_sigma_deg);
  Matrix6 cov = Matrix6::Zero();
  cov.diagonal() << sp * sp, sp * sp, sp * sp, sr * sr, sr * sr, sr * sr;
  return cov;
}

void Localizer::ResetGlobal() {
  Reset(Rigid3());
  state_.initialized = false;
  state_.reset_pending = false;
  state_.global_pending = true;
  filter_.Reset(Rigid3(), Matrix6::Identity());
  MotionFilterState fs = filter_.state();
  fs.valid = false;
  filter_.Restore(fs);
  state_.filter = fs;
}

void Localizer::SetCameraLevel(const CameraLevel& level) {
  level_ = level;
  relocalizer_.reset();
}

std::vector<Segment> Localizer::DetectSegments(const cv::Mat& gray, DetectionScratch* scratch,
                                               const DetectionMask* mask) const {
  std::vector<Segment> segments;
  DetectFrameSegments(*detector_, camera_, gray, scratch, &segments, mask);
  return segments;
}

double Localizer::PredictionError(const Rigid3& predicted, const Rigid3& estimate,
                                  const std::vector<MatchedEdge>& matched) const {
  const Rigid3 a = predicted.Inverse(), b = estimate.Inverse();
  double largest = 0;
  for (const MatchedEdge& me : matched) {
    for (const int v : {me.point_i, me.point_j}) {
      if (v < 0 || v >= static_cast<int>(model_->vertices.size())) continue;
      const Vector3 pa = a * model_->vertices[v], pb = b * model_->vertices[v];
      if (!(pa.z() > 0 && pb.z() > 0)) continue;  // an end behind the camera: its piece is clipped
      largest = std::max(largest, (camera_.ProjectIdeal(pa) - camera_.ProjectIdeal(pb)).norm());
    }
  }
  const double decayed = std::isfinite(state_.prediction_error_px) ? 0.8 * state_.prediction_error_px : 0.0;
  return std::max(largest, decayed);
}

bool Localizer::PredictionTrusted(bool init) const {
  return config_.bands.enabled && detector_ && detector_->SupportsMask() && config_.strategy == "prediction-first" &&
         !init && state_.initialized && !state_.global_pending && state_.candidates.empty() &&
         filter_.state().valid && state_.previous_fused && state_.consecutive_lost == 0 &&
         state_.consecutive_unfused == 0 && state_.confirm_remaining == 0 && state_.unverified_remaining == 0 &&
         state_.doubted_remaining == 0 && state_.relocalized_doubted_remaining == 0;
}

std::shared_ptr<const Relocalizer> Localizer::GetRelocalizer() const {
  if (!relocalizer_) {
    relocalizer_ = std::make_shared<const Relocalizer>(model_, camera_, motion_, level_, config_);
  }
  return relocalizer_;
}

std::optional<RelocalizationRequest> Localizer::TakeRelocalizationRequest() {
  std::optional<RelocalizationRequest> r = std::move(pending_request_);
  pending_request_.reset();
  return r;
}

RelocalizeResult Localizer::Relocalize(const cv::Mat& image) const {
  RelocalizeResult r;
  if (auto why = Check()) {
    r.reason = *why;
    return r;
  }
  const cv::Mat gray = ToGray8(image);
  if (gray.empty() || gray.cols != camera_.width || gray.rows != camera_.height) {
    r.reason = "the image is empty, of an unsupported type, or not of the camera's size";
    return r;
  }
  const Clock::time_point t0 = Clock::now();
  DetectionScratch scratch;  // a const call: not Step's buffers
  FrameEvidence evidence{model_.get(), &camera_, DetectSegments(gray, &scratch), {}, {}};
  r = GetRelocalizer()->Run(evidence);
  r.time_ms = MsSince(t0);
  return r;
}

Rigid3 Localizer::BringToPresent(const Rigid3& world_from_cam, long long at_step) const {
  Rigid3 pose = world_from_cam;
  for (const StepMotion& m : state_.recent_motions) {
    if (m.step > at_step && m.has_odometry) {
      pose = pose * filter_.OdometryMotion(m.prev_robot_from_robot, motion_.robot_from_cam).prev_cam_from_cam;
    }
  }
  return pose;
}

void Localizer::AcceptRelocalization(const RelocalizeResult& result, long long at_step) {
  const bool candidates = result.status == RelocalizeStatus::kAmbiguous ||
                          (result.status == RelocalizeStatus::kFailed && result.only_imprecise);
  if (candidates && !result.hypotheses.empty()) {
    const double best = result.hypotheses.front().score;
    // What the track still believes weighs in: a candidate the belief
    // excludes starts behind, so that a symmetric copy far from where the
    // odometry puts the robot needs clearly better images to be adopted.
    const double gate = filter_.InnovationGate(config_.integrity.innovation_gate_z);
    auto believed = [&](const PoseHypothesis& h) {
      return filter_.state().valid &&
             filter_.Innovation(BringToPresent(h.world_from_cam, at_step), result.covariance) <= gate;
    };
    // On the odometry alone, candidates end the stretch only when they show
    // a place well (the best fits as an OK pose must: its matches, their
    // error, the share of the visible edges) and none of them is the belief:
    // in a view too poor to fix the pose the search's candidates were often
    // all wrong (hall-601: 4 candidates 2-4 m off, the belief 5 cm off the
    // truth, the best with 4-6 matches; warehouse-639: 3 candidates 1-3 m
    // off, the best with 8 matches at 2.0 px covering 28 % of its view); a
    // robot carried elsewhere shows its new place.
    if (state_.coasted_frames > 0) {
      const PoseHypothesis& front = result.hypotheses.front();
      const bool shows_a_place = front.matches >= config_.status.min_matches_ok &&
                                 FitsAsOk(front.mean_error_px, front.coverage, config_);
      const bool keeps_the_belief =
          std::any_of(result.hypotheses.begin(), result.hypotheses.end(), [&](const PoseHypothesis& h) {
            return h.score >= kCandidateShare * best && believed(h);
          });
      if (!shows_a_place || keeps_the_belief) return;
    }
    // The poses that explain the image about as well as the best are told
    // apart over the next frames (a lone imprecise one: checked over them).
    state_.candidates.clear();
    // Complete: no hypothesis with the share is left out for their number.
    const size_t sharing = static_cast<size_t>(
        std::count_if(result.hypotheses.begin(), result.hypotheses.end(),
                      [&](const PoseHypothesis& h) { return h.score >= kCandidateShare * best; }));
    state_.candidates_complete = sharing <= kMaxCandidates;
    for (const PoseHypothesis& h : result.hypotheses) {
      if (h.score < kCandidateShare * best || state_.candidates.size() >= kMaxCandidates) break;
      state_.candidates.push_back(
          {BringToPresent(h.world_from_cam, at_step), believed(h) ? 0.0 : std::log(kCandidateDecision), 0});
    }
    return;
  }
  if (result.status != RelocalizeStatus::kOk || !result.world_from_cam.IsFinite()) return;
  state_.candidates.clear();
  state_.doubted_remaining = 0;  // a unique answer (an adopted candidate is unverified instead)
  // Unique by the relocalizer's threshold, yet a copy of it under the
  // model's symmetries explains half as much of the image or more: one image
  // chose between them, and the odometry cannot (it moves every copy alike).
  // The track tests it against its copies as a candidate it adopted
  // (warehouse-539 at odometry 150 %: the half-turn copy, 4.6 m off, explained
  // 1.67 times the truth, whose end of the aisle the model lacks; OK for 71 frames).
  state_.relocalized_doubted_remaining =
      config_.integrity.enabled && result.symmetric_ratio >= kUnverifiedRivalRatio ? kUnverifiedFrames : 0;
  Matrix6 cov = result.covariance;
  if (!cov.allFinite() || cov.isZero()) {
    const double sp = 0.02, sr = Deg2Rad(0.5);
    cov.setZero();
    cov.diagonal() << sp * sp, sp * sp, sp * sp, sr * sr, sr * sr, sr * sr;
  }
  filter_.Reset(result.world_from_cam, cov);
  // Bring the frame's pose to the present with the odometry of the steps since.
  for (const StepMotion& m : state_.recent_motions) {
    if (m.step <= at_step) continue;
    if (m.has_odometry) {
      filter_.Predict(filter_.OdometryMotion(m.prev_robot_from_robot, motion_.robot_from_cam), 0);
    }
  }
  state_.filter = filter_.state();
  state_.world_from_cam = filter_.state().world_from_cam;
  state_.initialized = true;
  state_.reset_pending = false;
  StartTrack();
  state_.confirm_remaining = std::max(1, config_.integrity.confirm_frames);
}

void Localizer::StartTrack() {
  state_.global_pending = false;
  state_.matched.clear();
  state_.last_motion = Rigid3();
  state_.consecutive_lost = 0;
  state_.coasted_frames = 0;
  state_.weakly_refused = false;
  state_.consecutive_unfused = 0;
  state_.unfused_doubtful = 0;
  state_.previous_fused = false;
  state_.separation_doubt = false;
  state_.prediction_error_px = IntegrityFigures::kNaN;
}

StepResult Localizer::Step(const cv::Mat& image, const Odometry& odometry, double timestamp) {
  const Clock::time_point t_start = Clock::now();
  StepResult result;
  ++state_.steps;
  pending_request_.reset();
  const int doubtful_before = state_.unfused_doubtful;  // this frame doubts the belief if it counts one
  const TrackerConfig& cfg = config_;
  const IntegrityOptions& icfg = cfg.integrity;
  const bool planar = motion_.model == MotionModel::kPlanar;
  // After LOST or dead reckoning the belief is the odometry's: M3 bounds widen.
  const double widen = state_.consecutive_lost > 0 || state_.coasted_frames > 0 ? cfg.m3.lost_bounds_scale : 1.0;
  const MotionBounds& bounds = planar ? cfg.m3.bounds : cfg.m3.free_bounds;
  std::vector<std::string> notes;  // non-fatal remarks that make a result DEGRADED

  // --- Odometry -------------------------------------------------------------
  std::optional<Rigid3> odom_now;
  std::optional<Rigid3> robot_motion;  // prev_robot_from_robot
  {
    const bool odom_finite = odometry.pose.IsFinite();
    if (odometry.kind != Odometry::Kind::kNone && !odom_finite) {
      notes.push_back("odometry is not finite; predicted without it");
    }
    if (odom_finite && odometry.kind == Odometry::Kind::kAbsolute) {
      odom_now = odometry.pose;
      if (state_.last_odom_from_robot) robot_motion = state_.last_odom_from_robot->Inverse() * odometry.pose;
    } else if (odom_finite && odometry.kind == Odometry::Kind::kRelative) {
      robot_motion = odometry.pose;
    }
  }
  // Absolute odometry is remembered even when the step fails, so that the next
  // prediction spans one frame; a non-finite one breaks the chain.
  if (odometry.kind == Odometry::Kind::kAbsolute) state_.last_odom_from_robot = odom_now;
  state_.recent_motions.push_back({state_.steps, robot_motion.has_value(), robot_motion.value_or(Rigid3())});
  while (state_.recent_motions.size() > 64) state_.recent_motions.pop_front();

  // --- Prediction -------------------------------------------------------
  const bool init = state_.reset_pending;
  const Rigid3 previous = filter_.state().valid ? filter_.state().world_from_cam : state_.world_from_cam;
  std::optional<PredictedMotion> step_motion;
  const MotionFilterState before_prediction = filter_.state();
  double scene_depth = 1.0;
  if (!init && state_.initialized && !state_.global_pending) {
    PredictedMotion m;
    if (cfg.prediction == PredictionMode::kOdometry && robot_motion) {
      m = filter_.OdometryMotion(*robot_motion, motion_.robot_from_cam);
    } else if (cfg.prediction != PredictionMode::kStatic) {
      m.prev_cam_from_cam = state_.last_motion;  // constant velocity (also without odometry this frame)
    }
    if (!m.prev_cam_from_cam.IsFinite()) m.prev_cam_from_cam = Rigid3();
    // The scene's depth sets the constant-velocity uncertainty's floor.
    double depth = 1.0;
    std::vector<double> depths;
    const Rigid3 cam_from_world_prev = previous.Inverse();
    for (const MatchedEdge& me : state_.matched) {
      if (me.point_i < 0 || me.point_i >= static_cast<int>(model_->vertices.size())) continue;
      depths.push_back((cam_from_world_prev * model_->vertices[me.point_i]).z());
    }
    if (!depths.empty()) {
      std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
      depth = std::max(0.05, depths[depths.size() / 2]);
    }
    filter_.Predict(m, depth);
    step_motion = m;
    scene_depth = depth;
  }
  Rigid3 predicted = filter_.state().valid ? filter_.state().world_from_cam : previous;
  if (!predicted.IsFinite()) predicted = previous;
  const bool from_odometry = step_motion && step_motion->from_odometry;
  result.integrity.from_odometry = from_odometry;
  // Whether this step's odometry scale is searched (distance, heading)
  // while the calibration has not learnt it (OdometryErrorModel::
  // scale_search_steps). Steps that teach the scale (as much as its prior)
  // are the ones where it matters; only at the start, before a step has
  // taught the distance: later the image's pose would make the prediction of
  // a step the odometry should vet (warehouse-515 at 50 %: a turn after 12
  // straight frames).
  // The odometry's step is long enough, or turns enough, to teach its scale.
  const bool long_step = robot_motion && robot_motion->translation.norm() >= kScaleTeachingStepM;
  const bool turn =
      robot_motion && Rad2Deg(RotationVector(robot_motion->RotationMatrix()).norm()) >= kScaleTeachingTurnDeg;
  bool search_translation = false, search_rotation = false;
  if (from_odometry && state_.previous_fused && filter_.state().valid && cfg.odometry.scale_search_steps > 1 &&
      !filter_.TranslationScaleLearnt()) {
    search_translation = long_step;
    search_rotation = !filter_.RotationScaleLearnt() && turn;
  }
  const bool search_scale = search_translation || search_rotation;
  // A scale search's step: M4 from `from` moved by the odometry at each pair
  // of scales tried; `*best` (M4 from the calibration's step) stands unless
  // one explains clearly more of the image (kScaleSearchGain). Returns the
  // winner's start (`from` moved at its scales), unchanged if `*best` stood.
  auto best_scaled_step = [&](const Rigid3& from, const std::vector<double>& translation_scales,
                              const std::vector<double>& rotation_scales,
                              const std::function<M4Outcome(const Rigid3&)>& refine, M4Outcome* best,
                              Rigid3 start) {
    double to_beat = best->valid ? kScaleSearchGain * best->support_px : 0;
    for (const double ks : translation_scales) {
      for (const double kr : rotation_scales) {
        const Rigid3 moved =
            from * filter_.OdometryMotion(*robot_motion, motion_.robot_from_cam, ks, kr).prev_cam_from_cam;
        M4Outcome e = refine(moved);
        if (!e.valid || e.support_px <= to_beat) continue;
        to_beat = e.support_px;
        *best = std::move(e);
        start = moved;
      }
    }
    return start;
  };


  auto finish = [&]() {
    result.has_last_trusted = state_.has_trusted;
    if (state_.has_trusted) {
      result.last_trusted_world_from_cam = state_.last_trusted;
      result.last_trusted_age_frames = state_.steps - state_.last_trusted_step;
      result.last_trusted_age_s = std::isfinite(timestamp) && std::isfinite(state_.last_trusted_time)
                                      ? timestamp - state_.last_trusted_time
                                      : IntegrityFigures::kNaN;
    }
    result.integrity.odometry_scale = filter_.TranslationScale();
    result.integrity.odometry_rotation_scale = filter_.RotationScale();
    state_.filter = filter_.state();
    result.times.total_ms = MsSince(t_start);
    return result;
  };
  // LOST: no pose. The result carries the last trusted pose, never an
  // extrapolation; the belief goes on by odometry (or stays) for the search.
  // The frame's estimate does not join the track (LOST, dead reckoning).
  auto leave_unfused = [&]() {
    state_.previous_passed = false;
    state_.previous_fused = false;
    state_.last_motion = Rigid3();
    state_.prediction_error_px = IntegrityFigures::kNaN;
    ++state_.consecutive_unfused;
  };
  auto set_lost = [&](const std::string& reason) {
    leave_unfused();
    result.status = TrackStatus::kLost;
    result.reason = reason;
    result.world_from_cam = state_.has_trusted ? state_.last_trusted : state_.world_from_cam;
    result.attitude = AttitudeFromCamFromWorld(result.world_from_cam.Inverse());
    result.covariance = Matrix6::Zero();
    result.matched.clear();
    state_.status = TrackStatus::kLost;
    ++state_.consecutive_lost;
    state_.coasted_frames = 0;
    state_.weakly_refused = false;
    ++state_.unfused_doubtful;
  };
  auto lost = [&](const std::string& reason) {
    set_lost(reason);
    return finish();
  };

  // The belief stood at the last step: fused, dead-reckoned, or refused only
  // as too weak a fit (a stretch on the odometry alone may start or go on).
  auto belief_stood = [&]() {
    return state_.previous_fused || state_.coasted_frames > 0 || state_.weakly_refused;
  };
  // Too few of the model's edges in view to fix the pose, and those few
  // where the belief puts them: dead reckoning, not LOST (CoastOptions).
  // `seen`: the model edges the prediction puts in view, and those matched.
  // `blank`: the image has no segment at all, so nothing could be matched:
  // it neither confirms nor contradicts the belief (a wall at arm's length).
  // ...and nothing since puts it in doubt (a loss, candidates, a pose under
  // test or being confirmed).
  auto belief_held = [&]() {
    return state_.consecutive_lost == 0 && state_.candidates.empty() && state_.unverified_remaining == 0 &&
           state_.confirm_remaining == 0 && belief_stood();
  };
  auto coast = [&](const std::pair<int, int>& seen, const std::string& why, bool blank = false) {
    const CoastOptions& co = cfg.coast;
    const bool view_agrees =
        seen.first < co.max_visible_edges && (blank || seen.second >= co.min_matched_fraction * seen.first);
    if (init || !from_odometry || !belief_held() || !view_agrees || state_.coasted_frames >= co.max_frames ||
        filter_.PositionSigma() > co.max_position_sigma_m) {
      return false;
    }
    ++state_.coasted_frames;
    state_.weakly_refused = false;
    state_.status = TrackStatus::kDegraded;
    leave_unfused();
    result.status = TrackStatus::kDegraded;
    result.path = "odometry";
    result.world_from_cam = predicted;
    result.attitude = AttitudeFromCamFromWorld(predicted.Inverse());
    result.covariance = filter_.state().covariance;
    result.visible_edges = seen.first;
    result.matched.clear();
    result.integrity.position_sigma_m = filter_.PositionSigma();
    result.integrity.rotation_sigma_deg = filter_.RotationSigmaDeg();
    result.reason = Format("on the odometry alone (frame %.0f of at most %.0f): %.0f model edges in view, ",
                           state_.coasted_frames, co.max_frames, seen.first) +
                    why;
    return true;
  };

  // --- Input checks -----------------------------------------------------
  if (auto why = Check()) return lost(*why);
  if (!state_.initialized && !state_.global_pending) {
    return lost("no initial pose: call Reset with the first pose, or ResetGlobal to localize from the image");
  }
  if (image.empty()) return lost("empty image");
  if (image.cols != camera_.width || image.rows != camera_.height) {
    return lost("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                ", the camera expects " + std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  }
  const cv::Mat gray = ToGray8(image);
  if (gray.empty()) return lost("unsupported image type (" + std::to_string(image.channels()) + " channels)");

  // --- Detection --------------------------------------------------------
  // A trusted prediction: only the bands around the edges it puts in view
  // (detection_bands.h). The whole image again below whenever the bands'
  // segments do not settle the frame by the prediction alone.
  const Clock::time_point t_detect = Clock::now();
  bool banded = false;
  if (PredictionTrusted(init) && !search_scale) {  // a scale search needs the whole image
    VisibilityOptions vo;
    vo.image_margin_px = 2 * cfg.bands.min_half_width_px;  // pieces just outside still have bands inside
    const DetectionBands bands =
        MarkDetectionBands(VisibleEdges(*model_, camera_, predicted.Inverse(), vo), camera_, predicted,
                           filter_.ActiveCovariance(), cfg.m4.max_distance_px, state_.prediction_error_px, cfg.bands,
                           &detection_mask_);
    banded = bands.coverage <= cfg.bands.max_coverage;
    if (banded) result.detection_coverage = bands.coverage;
  }
  FrameEvidence evidence{model_.get(), &camera_,
                         DetectSegments(gray, &detection_scratch_, banded ? &detection_mask_ : nullptr), {}, {}};
  auto detect_everywhere = [&]() {
    const Clock::time_point t = Clock::now();
    evidence.segments = DetectSegments(gray, &detection_scratch_);
    banded = false;
    result.detection_coverage = 1.0;
    result.segments = static_cast<int>(evidence.segments.size());
    result.times.detect_ms += MsSince(t);
  };
  result.segments = static_cast<int>(evidence.segments.size());
  result.times.detect_ms = MsSince(t_detect);
  if (banded && evidence.segments.size() < 3) detect_everywhere();
  if (evidence.segments.size() < 3) {
    const std::string why =
        "only " + std::to_string(evidence.segments.size()) + " segments detected (blank or featureless image?)";
    // A blank wall where the belief puts one: what M4 from the prediction
    // sees decides dead reckoning, as for any view with too few edges.
    if (!init && from_odometry) {
      const M4Outcome e = RefineM4(evidence, predicted, MakeM4RefineOptions(cfg, init, planar, motion_.up, widen));
      result.times.m4_ms = e.time_ms;
      if (coast({e.visible, e.valid ? static_cast<int>(e.matches.size()) : e.failed_matches}, why,
                evidence.segments.empty())) {
        return finish();
      }
    }
    return lost(why);
  }
  for (const MatchedEdge& m : state_.matched) {
    evidence.previous[m.edge_id] = m.segment;
    if (m.polarity_doubtful && !cfg.face_border.spare_doubtful_matches) evidence.previous_doubtful.insert(m.edge_id);
  }

  // Fills the result from an outcome (pose, matches, covariance).
  auto fill_from = [&](const M4Outcome& e) {
    result.world_from_cam = e.cam_from_world.Inverse();
    result.attitude = AttitudeFromCamFromWorld(e.cam_from_world);
    result.covariance = e.summary.covariance_valid ? e.summary.covariance : Matrix6::Zero();
    result.mean_error_px = e.summary.mean_error_px;
    result.visible_edges = e.visible;
    result.m4_rounds = e.rounds;
    result.matched.clear();
    for (size_t i = 0; i < e.matches.size(); ++i) {
      const M4Match& m = e.matches[i];
      MatchedEdge me;
      me.edge_id = m.edge_id;
      if (m.edge_id >= 0 && m.edge_id < static_cast<int>(model_->edges.size())) {
        me.point_i = model_->edges[m.edge_id].v1;
        me.point_j = model_->edges[m.edge_id].v2;
      }
      me.segment = evidence.segments[m.segment_index];
      me.residual_px = i < e.summary.residuals_px.size() ? e.summary.residuals_px[i] : 0.0;
      result.matched.push_back(me);
    }
  };

  // Global localization on this frame: adopts an OK answer as the new
  // (unconfirmed) pose. Returns whether it did.
  auto relocalize_here = [&](const std::string& why) {
    const Clock::time_point t = Clock::now();
    RelocalizeResult rr = GetRelocalizer()->Run(evidence);
    rr.time_ms = MsSince(t);
    result.times.relocalize_ms += rr.time_ms;
    result.relocalization = rr;
    if (rr.status != RelocalizeStatus::kOk) {
      result.reason += (result.reason.empty() ? "" : "; ") + std::string("global localization (") + why +
                       "): " + ToString(rr.status) + ", " + rr.reason;
      AcceptRelocalization(rr, state_.steps);  // an ambiguous answer: its candidates are told apart next
      return false;
    }
    AcceptRelocalization(rr, state_.steps);
    const M4Outcome e = RefineM4(evidence, rr.world_from_cam,
                                 MakeM4RefineOptions(cfg, true, planar, motion_.up));
    const bool refined = e.valid && e.matches.size() >= 3;
    if (refined) {
      fill_from(e);
      state_.matched = result.matched;
    } else {
      result.world_from_cam = rr.world_from_cam;
      result.attitude = AttitudeFromCamFromWorld(rr.world_from_cam.Inverse());
      result.covariance = rr.covariance;
    }
    result.status = TrackStatus::kDegraded;
    result.path = "global";
    result.reason = "relocalized (" + why + "): confirming over the next " +
                    std::to_string(state_.confirm_remaining) + " frames";
    result.integrity.confirming = state_.confirm_remaining;
    state_.status = TrackStatus::kDegraded;
    return true;
  };
  // The global search for this frame: handed to the caller's queue
  // (deferred), or run here.
  auto search = [&](const std::string& why) {
    if (cfg.relocalization.mode == "deferred") {
      result.wants_relocalization = true;
      pending_request_ = RelocalizationRequest{GetRelocalizer(), evidence.segments, state_.steps};
      return;
    }
    relocalize_here(why);
  };
  auto maybe_relocalize = [&]() {
    const RelocalizationOptions& ro = cfg.relocalization;
    if (ro.mode == "off") return;
    const bool lost_long = state_.consecutive_lost >= ro.after_lost_frames;
    // Refusals that doubt the belief, every after_unfused_frames of them; a
    // refused fit of most of the predicted view (only too noisy) does not.
    const bool rejected_long = state_.unfused_doubtful > doubtful_before &&
                               state_.unfused_doubtful >= ro.after_unfused_frames &&
                               state_.unfused_doubtful % ro.after_unfused_frames == 0;
    if (!lost_long && !rejected_long) return;
    search(lost_long ? std::to_string(state_.consecutive_lost) + " frames lost"
                     : std::to_string(state_.consecutive_unfused) + " frames refused");
  };

  // A stretch on the odometry alone searches as LOST frames do: a robot
  // carried into a poor view shows its new place to the search. An answer
  // that keeps the belief among its candidates lets the stretch go on
  // (AcceptRelocalization); a unique one, or candidates that all exclude
  // the belief, end it.
  auto search_while_coasting = [&]() {
    const RelocalizationOptions& ro = cfg.relocalization;
    if (ro.mode == "off" || state_.coasted_frames < ro.after_lost_frames) return;
    search(std::to_string(state_.coasted_frames) + " frames on the odometry alone");
  };

  // Telling apart an ambiguous relocalization's candidates: each is moved by
  // the odometry and refined by M4; their image support accumulates. Returns
  // whether one was adopted (the result then holds it); otherwise the result
  // is LOST, saying so, with the candidates as hypotheses.
  auto resolve_candidates = [&]() {
    const Clock::time_point t = Clock::now();
    M4RefineOptions o = MakeM4RefineOptions(cfg, false, planar, motion_.up);
    o.match.check_gradient = false;
    std::vector<M4Outcome> outcomes;
    double best = 0;
    // Before a fused step has taught the odometry's scale (a start from
    // nothing) the calibration is its range's middle, 1.33 for the default
    // 50-150 %: an odometry that is right moved every candidate a third too
    // far, and M4 from 10-20 cm off lost the right one in a sparse view
    // (hall-641 at 100 %: dropped after 2 frames, the run LOST throughout).
    // Then a candidate without scales of its own is moved at each scale the
    // track's scale search tries and keeps the step that explains the most;
    // from its refined steps it learns its scales, and keeps to them.
    const int steps = cfg.odometry.scale_search_steps;
    const bool translation_learnt = filter_.TranslationScaleLearnt();
    const bool rotation_learnt = filter_.RotationScaleLearnt();
    auto blend = [](double own, double seen) { return own > 0 ? 0.5 * (own + seen) : seen; };
    for (PoseCandidate& c : state_.candidates) {
      if (!robot_motion) {
        outcomes.push_back(RefineM4(evidence, c.world_from_cam, o));
      } else {
        const double kt = !translation_learnt && c.translation_scale > 0 ? c.translation_scale
                                                                         : filter_.TranslationScale();
        const double kr = !rotation_learnt && c.rotation_scale > 0 ? c.rotation_scale : filter_.RotationScale();
        const std::vector<double> translation_scales =
            ScalesTried(!translation_learnt && c.translation_scale <= 0 && long_step, kt, filter_, steps);
        const std::vector<double> rotation_scales =
            ScalesTried(!rotation_learnt && c.rotation_scale <= 0 && turn, kr, filter_, steps);
        // Its own (or the calibration's) step first; another must explain clearly more.
        const Rigid3 from = c.world_from_cam;
        const PredictedMotion step = filter_.OdometryMotion(*robot_motion, motion_.robot_from_cam, kt, kr);
        c.world_from_cam = from * step.prev_cam_from_cam;
        M4Outcome moved = RefineM4(evidence, c.world_from_cam, o);
        if (translation_scales.size() > 1 || rotation_scales.size() > 1) {
          c.world_from_cam = best_scaled_step(
              from, translation_scales, rotation_scales,
              [&](const Rigid3& start) { return RefineM4(evidence, start, o); }, &moved, c.world_from_cam);
        }
        if (moved.valid) {
          const auto [seen_t, seen_r] = filter_.ScalesOfStep(from, moved.cam_from_world.Inverse(), step);
          if (!translation_learnt && long_step) c.translation_scale = blend(c.translation_scale, seen_t);
          if (!rotation_learnt && turn) c.rotation_scale = blend(c.rotation_scale, seen_r);
        }
        outcomes.push_back(std::move(moved));
      }
      // Image support alone, not the global search's score: over several
      // frames its precision factor decided too soon on weak views (a
      // corridor's far end, 10-16 edges in view: a wrong candidate adopted
      // after 5 frames).
      if (outcomes.back().valid) best = std::max(best, outcomes.back().support_px);
    }
    std::vector<std::pair<PoseCandidate, M4Outcome>> kept;
    for (size_t i = 0; i < outcomes.size(); ++i) {
      PoseCandidate c = state_.candidates[i];
      M4Outcome& e = outcomes[i];
      const bool explains = e.valid && best > 0 && e.support_px >= 0.5 * best;
      if (explains) {
        c.world_from_cam = e.cam_from_world.Inverse();
        c.log_evidence += std::log(e.support_px / best);
        c.misses = 0;
      } else {
        // A frame where it explains little (a poor view) costs it as much as
        // half the best's support; twice in a row and it is dropped.
        c.log_evidence += std::log(0.5);
        if (++c.misses >= 2) continue;
      }
      ++c.frames;
      kept.emplace_back(c, std::move(e));
    }
    std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) {
      return a.first.log_evidence > b.first.log_evidence;
    });
    // Candidates M4 pulled onto the same pose are one: two copies would
    // never tell themselves apart.
    for (size_t i = 1; i < kept.size();) {
      const bool same = std::any_of(kept.begin(), kept.begin() + i, [&](const auto& better) {
        return !Distinct(better.first.world_from_cam, kept[i].first.world_from_cam, icfg.rival_min_distance_m,
                         icfg.rival_min_angle_deg);
      });
      if (same) {
        kept.erase(kept.begin() + i);
      } else {
        ++i;
      }
    }
    // The frame's lead, among what is left: a copy merged into a candidate
    // does not take it from that candidate.
    double best_kept = 0;
    for (const auto& [c, e] : kept) {
      if (c.misses == 0) best_kept = std::max(best_kept, e.support_px);
    }
    for (auto& [c, e] : kept) {
      if (c.misses == 0 && best_kept > 0 && e.support_px >= best_kept) ++c.leads;
    }
    result.times.relocalize_ms += MsSince(t);
    const bool mature = !kept.empty() && kept[0].first.frames >= kCandidateMinFrames && kept[0].first.misses == 0;
    const bool alone = mature && kept.size() == 1;
    const bool by_evidence = mature && kept.size() > 1 &&
                             kept[1].first.log_evidence - kept[0].first.log_evidence <= std::log(kCandidateDecision);
    // A lead on every frame decides sooner, but only among all the poses
    // the search found the image to allow.
    const int lead_frames = cfg.relocalization.candidate_lead_frames;
    auto led_every_frame = [](const PoseCandidate& c) { return c.leads == c.frames; };
    const bool by_lead = mature && kept.size() > 1 && state_.candidates_complete && lead_frames > 0 &&
                         kept[0].first.frames >= lead_frames && led_every_frame(kept[0].first) &&
                         std::none_of(kept.begin() + 1, kept.end(),  // a tie all along is no lead
                                      [&](const auto& k) { return led_every_frame(k.first); });
    const bool clear = by_evidence || by_lead;
    // The one that leads, or the last left, is adopted only once it also fits
    // this image as an OK pose must (its error, its share of the visible
    // edges; not the number of matches, which a sparse view never reaches):
    // of 162 adoptions in runs from nothing and after kidnaps (seeds 569-604,
    // 629-652), the 43 wrong ones (0.9-9.7 m or 6-180 deg off: the truth not
    // among the candidates, or a copy the images favoured) mostly fitted like
    // 4 of 41 visible edges or at 2-3.7 px, and 35 of them fail this; all 119
    // right ones pass it on the frame they were adopted.
    const bool fits = !kept.empty() && (!cfg.relocalization.adopt_fitting_only ||
                                        FitsAsOk(kept[0].second.summary.mean_error_px, kept[0].second.coverage, cfg));
    if ((alone || clear) && fits) {
      RelocalizeResult rr;
      rr.status = RelocalizeStatus::kOk;
      rr.world_from_cam = kept[0].first.world_from_cam;
      rr.covariance = ImageCovariance(kept[0].second, icfg.pixel_sigma_floor);
      rr.reason = alone         ? "the other candidates stopped explaining the images"
                  : by_evidence ? Format("over %.0f frames it explained the images %.1f times better than the next",
                                         kept[0].first.frames,
                                         std::exp(kept[0].first.log_evidence - kept[1].first.log_evidence))
                                : Format("it explained the most of each of %.0f images (%.2f times the next)",
                                         kept[0].first.frames,
                                         std::exp(kept[0].first.log_evidence - kept[1].first.log_evidence));
      AcceptRelocalization(rr, state_.steps);
      // The track starts from the scales the candidate's steps showed, as
      // uncertain as the calibration's prior (its scale search goes on).
      if (!translation_learnt) filter_.SetTranslationScale(kept[0].first.translation_scale);
      if (!rotation_learnt) filter_.SetRotationScale(kept[0].first.rotation_scale);
      state_.filter = filter_.state();
      state_.unverified_remaining = kUnverifiedFrames;
      fill_from(kept[0].second);
      state_.matched = result.matched;
      result.status = TrackStatus::kDegraded;
      result.path = "global";
      result.reason = "relocalized (ambiguity resolved: " + rr.reason + "): confirming over the next " +
                      std::to_string(state_.confirm_remaining) + " frames";
      result.integrity.confirming = state_.confirm_remaining;
      result.relocalization = rr;
      state_.status = TrackStatus::kDegraded;
      return true;
    }
    state_.candidates.clear();
    for (auto& [c, e] : kept) state_.candidates.push_back(c);
    if (state_.candidates.empty() || state_.candidates.front().frames >= kCandidateMaxFrames) {
      state_.candidates.clear();
      set_lost("the ambiguous relocalization's candidates could not be told apart");
      return false;
    }
    std::string why =
        state_.candidates.size() == 1
            ? std::string("one candidate pose from a global localization; checking it over the next frames")
            : "ambiguous: " + std::to_string(state_.candidates.size()) +
                  " candidate poses explain the images alike; telling them apart by odometry and images";
    if (alone || clear) {
      why += std::string("; the ") + (alone ? "one left" : "leading one") +
             Format(" fits this image poorly (mean error %.2f px, %.0f%% of the visible edges matched; adopting "
                    "needs <= %.2f px, %.0f%%)",
                    kept[0].second.summary.mean_error_px, 100 * kept[0].second.coverage, cfg.status.max_error_ok_px,
                    100 * cfg.integrity.min_coverage_ok);
    }
    set_lost(why);
    RelocalizeResult rr;
    rr.status = RelocalizeStatus::kAmbiguous;
    for (auto& [c, e] : kept) {
      PoseHypothesis h = HypothesisOf(e, cfg.relocalization.precision_exponent);
      h.world_from_cam = c.world_from_cam;
      rr.hypotheses.push_back(h);
    }
    rr.reason = result.reason;
    result.relocalization = rr;
    return false;
  };
  // After a frame the track did not take: the candidates if any (LOST while
  // they are told apart), else perhaps a new global localization.
  auto after_refusal = [&]() {
    if (!state_.candidates.empty()) {
      if (resolve_candidates()) return;
      if (!state_.candidates.empty()) return;
    }
    maybe_relocalize();
  };

  // --- No pose yet: global localization ---------------------------------
  if (state_.global_pending && !state_.candidates.empty()) {
    if (!resolve_candidates() && state_.candidates.empty()) maybe_relocalize();
    return finish();
  }
  if (state_.global_pending) {
    const RelocalizationOptions& ro = cfg.relocalization;
    if (ro.mode == "off") return lost("no pose, and relocalization is off");
    if (ro.mode == "deferred") {
      set_lost("no pose yet: localizing from the image");
      result.wants_relocalization = true;
      pending_request_ = RelocalizationRequest{GetRelocalizer(), evidence.segments, state_.steps};
      return finish();
    }
    set_lost("no pose yet");
    result.reason.clear();
    if (!relocalize_here("no prior pose")) {
      const std::string why = result.reason;
      set_lost("no pose yet: " + why);
      --state_.consecutive_lost;  // counted once
      --state_.consecutive_unfused;
      --state_.unfused_doubtful;
    }
    return finish();
  }

  // An ambiguous global localization doubts the belief (it ran after frames
  // that disagreed with it): a pose the track takes from the belief while
  // its candidates are told apart was picked among them by that belief (a
  // robot carried one shelf along an aisle sees the place the odometry
  // expects: 2.4 m off, OK). The track goes on from it, but it is OK only
  // once the images tell it from its symmetric copies.
  const bool belief_picks = icfg.enabled && state_.candidates.size() > 1;
  // The pose is under test: its symmetric copies are its rivals even where
  // the prediction excludes them, refined alike (below).
  const bool under_test = state_.unverified_remaining > 0 || belief_picks || state_.doubted_remaining > 0 ||
                          state_.relocalized_doubted_remaining > 0;

  // --- M4 from the prediction, M3 when that fails ------------------------
  M4RefineOptions m4 = MakeM4RefineOptions(cfg, init, planar, motion_.up, widen);
  double m4_ms = 0;
  auto run_m4 = [&](const Rigid3& start, const M4RefineOptions& o) {
    M4Outcome e = RefineM4(evidence, start, o);
    m4_ms += e.time_ms;
    return e;
  };
  // The scale not learnt yet: M4 (without the odometry's prior) from the
  // odometry's step at the calibration's scale and at each scale tried. The
  // pose that explains clearly the most image (the calibration's start's,
  // unless another explains more by kScaleSearchGain) sets the step's scales,
  // which make the prediction: the belief moved by them, its uncertainty the
  // same, so that M2's prior does not pull the image towards the range's middle.
  if (search_scale) {
    const int n = cfg.odometry.scale_search_steps;
    const std::vector<double> translation_scales =
        ScalesTried(search_translation, filter_.TranslationScale(), filter_, n);
    const std::vector<double> rotation_scales = ScalesTried(search_rotation, filter_.RotationScale(), filter_, n);
    result.integrity.scale_search_starts = 1 + static_cast<int>(translation_scales.size() * rotation_scales.size());
    M4Outcome best = run_m4(predicted, m4);
    best_scaled_step(previous, translation_scales, rotation_scales,
                     [&](const Rigid3& start) { return run_m4(start, m4); }, &best, predicted);
    if (best.valid) {
      const auto [ks, kr] = filter_.ScalesOfStep(previous, best.cam_from_world.Inverse(), *step_motion);
      const PredictedMotion m = filter_.OdometryMotion(*robot_motion, motion_.robot_from_cam, ks, kr);
      filter_.Restore(before_prediction);
      filter_.Predict(m, scene_depth);
      step_motion = m;
      predicted = filter_.state().world_from_cam;
    }
  }
  M4RefineOptions m4_prior = m4;
  if (icfg.enabled && icfg.odometry_prior && from_odometry) {
    m4_prior.m2.prior = PosePrior{predicted, filter_.ActiveCovariance(), icfg.prior_pixel_sigma};
    m4_prior.prior_noise_max_matches = icfg.prior_noise_max_matches;
    m4_prior.prior_max_pixel_sigma = icfg.prior_max_pixel_sigma;
  }
  auto judge = [&](const M4Outcome& e) {
    return JudgeBasic(e, cfg.status, !init, previous, motion_, bounds, widen);
  };
  auto innovation = [&](const M4Outcome& e) {
    if (!e.valid) return std::numeric_limits<double>::infinity();
    return filter_.Innovation(e.cam_from_world.Inverse(), ImageCovariance(e, icfg.pixel_sigma_floor));
  };
  const double gate = filter_.InnovationGate(icfg.innovation_gate_z);
  // After a reset the prediction is the given pose with the reset
  // uncertainty: an image that puts the camera far from it is not OK either.
  auto consistent = [&](double nu) { return !icfg.enabled || !(nu > gate); };
  // The estimate moved by the model's symmetries, where the prediction
  // cannot exclude it (a cabinet along, the aisle seen from its other end):
  // the starts of the symmetric rivals (integrity below).
  auto symmetric_starts = [&](const M4Outcome& e) {
    std::vector<Rigid3> starts;
    if (!icfg.enabled || !e.valid) return starts;
    const Rigid3 est = e.cam_from_world.Inverse();
    const Matrix6 cov = ImageCovariance(e, icfg.pixel_sigma_floor);
    for (const StructureSymmetry& sym : symmetries_) {
      for (const Rigid3& S : sym.Moves()) {
        const Rigid3 start = S * est;
        if (!under_test && filter_.Innovation(start, cov) > gate) continue;
        starts.push_back(start);
      }
    }
    return starts;
  };

  M4Outcome chosen;
  BasicVerdict verdict;
  // What M4 from the prediction saw: model edges in view, edges matched.
  std::optional<std::pair<int, int>> at_prediction;
  auto note_prediction = [&](const M4Outcome& e) {
    at_prediction = {e.visible, e.valid ? static_cast<int>(e.matches.size()) : e.failed_matches};
  };
  M3SearchResult m3;
  bool m3_ran = false;
  M4Outcome other;  // the other path's outcome, a rival when distinct
  if (init) {
    result.path = "init";
    // Planar M2 keeps the start's height and tilt: the mount's when known
    // (a pose from manual correspondences has the image fit's).
    chosen = run_m4(planar && level_ ? WithLevel(predicted, *level_, motion_.up) : predicted, m4);
    verdict = judge(chosen);
  } else {
    const bool prediction_first = cfg.strategy == "prediction-first";
    bool done = false;
    M4Outcome from_prediction;
    BasicVerdict pred_verdict;
    if (prediction_first) {
      from_prediction = run_m4(predicted, m4_prior);
      note_prediction(from_prediction);
      pred_verdict = judge(from_prediction);
      auto accepted = [&]() {
        return pred_verdict.status == TrackStatus::kOk && consistent(innovation(from_prediction));
      };
      // The bands hold the evidence of the prediction's pose only: M3 and
      // the rivals (whose support is compared with it) need the whole image.
      if (banded && (!accepted() || !symmetric_starts(from_prediction).empty())) {
        detect_everywhere();
        from_prediction = run_m4(predicted, m4_prior);
        note_prediction(from_prediction);
        pred_verdict = judge(from_prediction);
      }
      if (accepted()) {
        chosen = std::move(from_prediction);
        verdict = pred_verdict;
        result.path = "prediction";
        done = true;
      }
    }
    if (!done) {
      std::vector<PreviousMatch> prev;
      for (const MatchedEdge& me : state_.matched) prev.push_back({me.edge_id, me.segment});
      m3 = SearchM3(evidence, prev, previous, predicted, motion_.model, motion_.up, cfg.m3, widen);
      m3_ran = true;
      result.m3_candidates = m3.candidates;
      result.m3_triplets = m3.triplets;
      result.m3_solutions = m3.solutions;
      result.accumulator_peak = m3.peak_votes;
      result.times.m3_ms += m3.time_ms;
      result.path = prediction_first ? "prediction+m3" : "m3";
      M4Outcome from_m3;
      BasicVerdict m3_verdict;
      if (m3.peak) {
        from_m3 = run_m4(*m3.peak, m4);
        // Refined again with the odometry's prior, as the prediction's pose
        // is, where the image agrees with the prediction: a direction the few
        // matches leave free then follows the odometry (a triplet on a
        // stripe's side pulled sparse painted halls 7-20 cm off). Not where
        // it disagrees, nor while the track is lost or its pose under test:
        // the prior would pull a pose found after a carry back towards the
        // belief (hall-585 carried into a poor view: never right again).
        if (icfg.m3_odometry_prior && m4_prior.m2.prior && state_.consecutive_lost == 0 && !under_test &&
            from_m3.valid && consistent(innovation(from_m3))) {
          M4Outcome with_prior = run_m4(*m3.peak, m4_prior);
          if (with_prior.valid) from_m3 = std::move(with_prior);
        }
        m3_verdict = judge(from_m3);
      } else {
        m3_verdict.reason = "M3: no consistent M1 solution (" + std::to_string(m3.candidates) + " candidates, " +
                            std::to_string(m3.triplets) + " triplets)";
      }
      if (!prediction_first && m3_verdict.status == TrackStatus::kLost) {
        // The paper's path; M4 from the prediction only as a fallback.
        from_prediction = run_m4(predicted, m4_prior);
        note_prediction(from_prediction);
        pred_verdict = judge(from_prediction);
      }
      const bool pred_ran = prediction_first || m3_verdict.status == TrackStatus::kLost;
      // The better outcome: status first, then consistency with the
      // prediction, then the image length explained.
      auto rank = [&](const BasicVerdict& j, const M4Outcome& e) {
        return std::make_tuple(Rank(j.status), consistent(innovation(e)) ? 1 : 0, e.support_px);
      };
      if (m3.peak && (!pred_ran || rank(m3_verdict, from_m3) >= rank(pred_verdict, from_prediction))) {
        chosen = std::move(from_m3);
        verdict = m3_verdict;
        if (pred_ran) other = std::move(from_prediction);
      } else {
        chosen = std::move(from_prediction);
        verdict = pred_verdict;
        if (m3.peak) other = std::move(from_m3);
        if (!prediction_first) result.path = "m3+prediction";
        if (verdict.status == TrackStatus::kLost && !m3_verdict.reason.empty()) {
          verdict.reason = m3_verdict.reason + "; from the prediction: " + pred_verdict.reason;
        }
      }
    }
  }
  result.times.m4_ms = m4_ms;
  result.m4_rounds = chosen.rounds;

  if (verdict.status == TrackStatus::kLost) {
    const std::string why = verdict.reason.empty() ? "no consistent pose" : verdict.reason;
    // No fix: M4 found no pose, or one of a few matches fitted too poorly to be tracked.
    const bool no_fix = !chosen.valid || (static_cast<int>(chosen.matches.size()) < cfg.status.min_matches_ok &&
                                          chosen.summary.mean_error_px > cfg.status.max_error_tracked_px);
    if (no_fix && at_prediction && coast(*at_prediction, why)) {
      search_while_coasting();
      return finish();
    }
    set_lost(why);
    // The belief moved by the odometry is the next frame's prediction.
    after_refusal();
    return finish();
  }

  // --- Integrity ---------------------------------------------------------
  const Clock::time_point t_integrity = Clock::now();
  IntegrityFigures& fig = result.integrity;
  fig.innovation_gate = gate;
  Matrix6 image_cov = ImageCovariance(chosen, icfg.pixel_sigma_floor);
  double nu = innovation(chosen);

  // Rivals: other poses that explain the image about as well.
  struct Rival {
    M4Outcome outcome;
    double innovation = 0;
  };
  std::vector<Rival> rivals;
  std::vector<M4Outcome> distant_copies;  // under test: rivals out of the motion's bounds (below)
  const double m4_before_rivals = m4_ms;
  if (icfg.enabled && consistent(nu)) {
    const Rigid3 est = chosen.cam_from_world.Inverse();
    auto add_rival = [&](M4Outcome e) {
      if (!e.valid) return;
      const Rigid3 pose = e.cam_from_world.Inverse();
      if (judge(e).status == TrackStatus::kLost) {
        // A pose under test is told from its copies wherever they lie: its
        // own motion from the previous pose is what is in doubt, so a copy
        // dropped only for a motion out of bounds from there still counts
        // against it (every copy of an aisle seen from its other end is:
        // corridor-576 after a kidnap, its truth 7 m away at 1.09 times the
        // estimate's support, dropped so on each frame; "told apart", the
        // estimate was OK 180 deg off). It does not make the frame
        // ambiguous: the track's own decisions stay the prediction's.
        if (under_test && Distinct(pose, est, icfg.rival_min_distance_m, icfg.rival_min_angle_deg) &&
            JudgeBasic(e, cfg.status, false, previous, motion_, bounds, widen).status != TrackStatus::kLost) {
          distant_copies.push_back(std::move(e));
        }
        return;
      }
      if (!Distinct(pose, est, icfg.rival_min_distance_m, icfg.rival_min_angle_deg)) return;
      for (const Rival& r : rivals) {
        if (!Distinct(pose, r.outcome.cam_from_world.Inverse(), icfg.rival_min_distance_m,
                      icfg.rival_min_angle_deg)) {
          return;
        }
      }
      const double nu_r = innovation(e);
      rivals.push_back({std::move(e), nu_r});
    };
    add_rival(std::move(other));
    // While the pose is under test (unverified, doubted), its rivals are
    // refined without the gradient test: that test holds an edge to the
    // polarity of its match at the previous step, the estimate's, which a
    // copy seen from the other end of an aisle reverses (a wrong copy passed
    // as told apart, its truth at 43 % of its support, and was OK 10 m off).
    M4RefineOptions rival_m4 = m4;
    if (under_test) rival_m4.match.check_gradient = false;
    if (m3_ran && m3.runner_up && m3.runner_up_votes * 2 >= m3.peak_votes) {
      ++fig.rivals_checked;
      add_rival(run_m4(*m3.runner_up, rival_m4));
    }
    for (const Rigid3& start : symmetric_starts(chosen)) {
      ++fig.rivals_checked;
      add_rival(run_m4(start, rival_m4));
    }
  }
  // A rival that the prediction accepts and that explains more of the image
  // than the estimate wins; the estimate becomes its rival.
  for (Rival& r : rivals) {
    if (!(r.innovation > gate) && r.outcome.support_px > chosen.support_px * 1.02) {
      const BasicVerdict rv = judge(r.outcome);
      if (Rank(rv.status) >= Rank(verdict.status)) {
        std::swap(chosen, r.outcome);
        std::swap(nu, r.innovation);
        verdict = rv;
        image_cov = ImageCovariance(chosen, icfg.pixel_sigma_floor);
      }
    }
  }
  const Rigid3 estimate = chosen.cam_from_world.Inverse();
  bool ambiguous = false;
  double strongest_rival_ratio = 0;  // excluded or not
  // Rivals explaining half as much or more: a pose under test is not told from them.
  std::vector<Rigid3> untold;
  Rigid3 rival_pose;                 // the rival that decides (fig.rival_*)
  {
    double best_ratio = -1;
    for (const Rival& r : rivals) {
      const double ratio = chosen.support_px > 0 ? r.outcome.support_px / chosen.support_px : 0.0;
      strongest_rival_ratio = std::max(strongest_rival_ratio, ratio);
      if (ratio >= kUnverifiedRivalRatio) untold.push_back(r.outcome.cam_from_world.Inverse());
      // The prediction (after a reset: the given pose) excludes it.
      // Not while the track is unverified: its prediction is the choice under test.
      const bool excluded = icfg.enabled && r.innovation > gate && state_.unverified_remaining == 0;
      // The strongest rival the prediction does not exclude decides; else the strongest.
      const bool better = best_ratio < 0 || (fig.rival_excluded && !excluded) ||
                          (fig.rival_excluded == excluded && ratio > best_ratio);
      if (better) {
        best_ratio = ratio;
        fig.rival_ratio = ratio;
        const Rigid3 pose = r.outcome.cam_from_world.Inverse();
        rival_pose = pose;
        fig.rival_distance_m = PositionDistance(pose, estimate);
        fig.rival_angle_deg = RotationDistanceDeg(pose, estimate);
        fig.rival_excluded = excluded;
      }
    }
    ambiguous = best_ratio >= icfg.rival_ratio && !fig.rival_excluded;
    // Those count when they explain the image alike (rival_ratio, as an
    // ambiguous frame's rival): a corridor's half-turn copy shares its long
    // lines and explains 50-80 % of the truth's support on most frames, and
    // the track would never be OK again after a kidnap there.
    for (const M4Outcome& e : distant_copies) {
      const double ratio = chosen.support_px > 0 ? e.support_px / chosen.support_px : 0.0;
      if (ratio < icfg.rival_ratio) continue;
      strongest_rival_ratio = std::max(strongest_rival_ratio, ratio);
      untold.push_back(e.cam_from_world.Inverse());
    }
  }
  fig.innovation_sigma = nu;
  fig.support_px = chosen.support_px;
  fig.coverage = chosen.coverage;
  fig.spread = chosen.spread;
  fig.image_position_sigma_m = filter_.PositionSigma(image_cov);
  fig.image_rotation_sigma_deg = filter_.RotationSigmaDeg(image_cov);
  // Solution separation: the pose fitted again without its doubtful matches
  // must stay put (core/tracking/solution_separation.h).
  SolutionSeparation sep;
  if (verdict.status == TrackStatus::kOk) {
    sep = MeasureSolutionSeparation(chosen, evidence.segments, camera_, m4.m2, icfg, cfg.face_border);
  }
  fig.twin_matches = sep.twin_matches;
  fig.twin_shift_m = sep.twin_shift_m;
  fig.twin_shift_deg = sep.twin_shift_deg;
  fig.leave_out_shift_m = sep.leave_out_shift_m;
  fig.leave_out_shift_deg = sep.leave_out_shift_deg;
  const bool is_consistent = consistent(nu);
  // A poor fit (high error, few of the visible edges) does not move the
  // track: it could be the prediction's pull on an image of elsewhere.
  const bool weak = verdict.status == TrackStatus::kDegraded &&
                    (chosen.summary.mean_error_px > cfg.status.max_error_ok_px ||
                     chosen.coverage < icfg.min_coverage_ok);
  const bool fuse = is_consistent && !ambiguous && !(icfg.enabled && weak);
  // Refused only for its error while it matches most of the visible edges
  // where the belief puts them: the belief stands (paint or print beside a
  // few edges does this), and a global search would only find its symmetric
  // copies. After a kidnap the fit explains little of the view instead.
  const bool noisy_fit_of_the_prediction = is_consistent && !ambiguous && weak &&
                                           chosen.coverage >= cfg.relocalization.supporting_coverage;
  // The reported pose's covariance: the track's once fused (not M2's own,
  // scaled by the fit's residuals without the pixel floor: about half the
  // sigma, which OK frames' errors exceeded); a refused frame reports the
  // image's pose, not the belief, so its covariance says how far off that
  // may be (before 2026-12-23: the belief's sigma, which 35 % of such poses
  // with under 8 matches exceeded threefold over 12 seed sets).
  MotionFilter fused = filter_;
  Matrix6 reported_cov;
  if (fuse) {
    const Rigid3 previous_fused = previous;
    fused.Fuse(estimate, image_cov, state_.previous_fused && !init ? step_motion : std::nullopt,
               state_.previous_fused && !init ? &previous_fused : nullptr);
    reported_cov = fused.state().covariance;
    // A pose under test that this frame does not tell from its copies (it
    // stays unverified, below) is as uncertain as its offset to them: the
    // track goes on from it, but it may be the copy (runs from nothing:
    // poses 0.4-10 m or 180 deg off, reported with a sigma of 6-9 mm).
    if (under_test) reported_cov = WidenedTowards(reported_cov, estimate, untold);
  } else {
    std::vector<Rigid3> weighed = {predicted};
    if (ambiguous) weighed.push_back(rival_pose);
    reported_cov = WidenedTowards(image_cov, estimate, weighed);
  }
  fig.position_sigma_m = filter_.PositionSigma(reported_cov);
  fig.rotation_sigma_deg = filter_.RotationSigmaDeg(reported_cov);
  fig.fused = fuse;

  // --- The verdict --------------------------------------------------------
  std::string reasons;
  if (verdict.status == TrackStatus::kDegraded) AddReason(&reasons, verdict.reason);
  if (icfg.enabled) {
    if (!is_consistent) {
      const char* prediction = init ? "given pose" : from_odometry ? "odometry" : "motion model";
      AddReason(&reasons, std::string("inconsistent with the ") + prediction +
                              Format(": %.1f sigma > %.1f (the image puts the camera %.2f m and %.1f deg from "
                                     "the prediction)",
                                     nu, gate, PositionDistance(estimate, predicted),
                                     RotationDistanceDeg(estimate, predicted)));
    }
    if (ambiguous) {
      AddReason(&reasons, Format("ambiguous: a pose %.2f m and %.1f deg away explains %.0f%% as much of the image",
                                 fig.rival_distance_m, fig.rival_angle_deg, 100 * fig.rival_ratio));
    }
    if (fuse && (fig.position_sigma_m > icfg.max_position_sigma_m ||
                 fig.rotation_sigma_deg > icfg.max_rotation_sigma_deg)) {
      AddReason(&reasons, Format("uncertain: sigma %.3f m, %.2f deg (OK needs <= %.3f m, %.2f deg)",
                                 fig.position_sigma_m, fig.rotation_sigma_deg, icfg.max_position_sigma_m,
                                 icfg.max_rotation_sigma_deg));
    }
    if (fuse && fig.image_position_sigma_m > icfg.max_image_position_sigma_m) {
      AddReason(&reasons, Format("uncertain: the image alone fixes the position to %.3f m (OK needs <= %.3f m)",
                                 fig.image_position_sigma_m, icfg.max_image_position_sigma_m));
    }
    // Solution separation: the pose fitted without some matches moved too far.
    auto separation = [&](bool exceeds, const std::string& what, double shift_m, double shift_deg) {
      if (!exceeds) return;
      AddReason(&reasons, what + Format(" it moves %.3f m, %.2f deg", shift_m, shift_deg) +
                              Format(" (OK needs <= %.3f m, %.2f deg)", icfg.max_twin_shift_m,
                                     icfg.max_twin_shift_deg));
    };
    separation(sep.TwinsExceed(icfg),
               Format("the pose rests on %.0f matches a parallel line beside could stand for: without them",
                      sep.twin_matches),
               sep.twin_shift_m, sep.twin_shift_deg);
    if (sep.TwinsUnchecked(icfg)) AddReason(&reasons, TwinsUncheckedReason(sep, icfg));
    separation(sep.LeaveOutExceeds(icfg),
               Format("the pose rests on one of its matches (its %.0f longest lines, the %.0f that hold it most): "
                      "without it",
                      icfg.leave_out_longest, icfg.leave_out_strongest),
               sep.leave_out_shift_m, sep.leave_out_shift_deg);
    if (chosen.coverage < icfg.min_coverage_ok) {
      AddReason(&reasons, Format("%.0f%% of the visible edges matched (OK needs %.0f%%)", 100 * chosen.coverage,
                                 100 * icfg.min_coverage_ok));
    }
    if (chosen.spread < icfg.min_spread_ok) {
      AddReason(&reasons, Format("matches reach %.0f%% of the image the model covers (OK needs %.0f%%)",
                                 100 * chosen.spread, 100 * icfg.min_spread_ok));
    }
  }
  for (const std::string& n : notes) AddReason(&reasons, n);
  // OK needs two frames in a row that pass (a given first pose counts as
  // one): a single frame that passes after doubtful ones may be a jump to a
  // wrong but consistent pose. After a pose that rested on its doubtful
  // matches, three: the choices that held it may hold the next frames too,
  // their shift below the bound on one frame and above it on the next (paint
  // beside the borders: over 11 seed sets of g, of 476 frames OK as the
  // second to pass after such a frame 6 were 3-4.9 cm off, ten times the
  // share over all OK frames). A relocalization's own counters stand for
  // these while they run.
  const bool passes = fuse && reasons.empty();
  if (icfg.enabled && icfg.confirm_after_separation && sep.Exceeds(icfg)) state_.separation_doubt = true;
  const bool confirmable = icfg.enabled && passes && !init && state_.confirm_remaining == 0 &&
                           state_.unverified_remaining == 0;
  if (confirmable && !state_.previous_passed) {
    AddReason(&reasons, "confirming: the previous frame was not OK");
  } else if (confirmable && state_.separation_doubt) {
    AddReason(&reasons, "confirming: a pose that rested on its doubtful matches came before");
    state_.separation_doubt = false;
  }
  // A given pose counts as the first of the two only when the image agrees
  // with it within its stated uncertainty: otherwise one of the two is wrong.
  if (icfg.enabled && passes && init) {
    const double moved_m = PositionDistance(estimate, predicted);
    const double moved_deg = RotationDistanceDeg(estimate, predicted);
    if (moved_m > icfg.reset_position_sigma_m || moved_deg > icfg.reset_rotation_sigma_deg) {
      AddReason(&reasons, Format("confirming: the image moves the given pose %.3f m, %.2f deg (more than its sigma "
                                 "%.3f m, %.1f deg)",
                                 moved_m, moved_deg, icfg.reset_position_sigma_m, icfg.reset_rotation_sigma_deg));
    }
  }
  state_.previous_passed = passes;
  if (fuse && state_.confirm_remaining > 0) {
    --state_.confirm_remaining;
    if (state_.confirm_remaining > 0) {
      AddReason(&reasons, "relocalized: confirming, " + std::to_string(state_.confirm_remaining) +
                              " more consistent frames needed");
    }
  }
  fig.confirming = state_.confirm_remaining;
  // A pose under test is told from its symmetric copies on a frame where no
  // rival, copies included whether the prediction excludes them or not (and
  // those beyond the motion's bounds that explain the image alike, above),
  // explains half as much of the image; until that happened on enough
  // frames it is not OK.
  auto verify = [&](int* remaining, const std::string& chosen_how) {
    if (*remaining == 0) return;
    if (fuse && strongest_rival_ratio < kUnverifiedRivalRatio) --*remaining;
    if (*remaining > 0 || !fuse) {
      AddReason(&reasons, "unverified: " + chosen_how + "; OK once " + std::to_string(std::max(1, *remaining)) +
                              " more frames tell it from its symmetric copies");
    }
  };
  verify(&state_.unverified_remaining, "chosen among ambiguous candidates");
  if (fuse && belief_picks) state_.doubted_remaining = kUnverifiedFrames;
  verify(&state_.doubted_remaining, "the belief picked it among an ambiguous global localization's candidates");
  verify(&state_.relocalized_doubted_remaining,
         "a global localization told it by one image from a symmetric copy explaining half as much");
  result.times.integrity_ms = MsSince(t_integrity) - (m4_ms - m4_before_rivals);
  result.times.m4_ms = m4_ms;

  // --- State ---------------------------------------------------------------
  if (fuse) {
    fill_from(chosen);
    result.covariance = reported_cov;
    result.status = reasons.empty() ? TrackStatus::kOk : TrackStatus::kDegraded;
    result.reason = reasons;
    filter_ = fused;
    state_.last_motion = init ? Rigid3() : previous.Inverse() * estimate;
    state_.world_from_cam = estimate;
    // A match stands on a frame that passed its checks, or on the polarity
    // of one that did, which the gradient test held it to.
    for (MatchedEdge& m : result.matched) {
      const bool held =
          HoldsTrustedPolarity(m.edge_id, evidence.previous, evidence.previous_doubtful, m4.match.check_gradient);
      m.polarity_doubtful = !passes && !held;
    }
    state_.matched = result.matched;
    state_.prediction_error_px = init ? IntegrityFigures::kNaN : PredictionError(predicted, estimate, result.matched);
    state_.previous_fused = true;
    state_.consecutive_unfused = 0;
    state_.unfused_doubtful = 0;
    state_.coasted_frames = 0;
    state_.weakly_refused = false;
    if (result.status == TrackStatus::kOk) {
      state_.has_trusted = true;
      state_.last_trusted = estimate;
      state_.last_trusted_step = state_.steps;
      state_.last_trusted_time = timestamp;
    }
  } else {
    // Rejected: the image's best pose is reported, DEGRADED with the reason,
    // but the track goes on from the prediction (the belief), which the next
    // frame is predicted from; a run of rejections calls for relocalization.
    fill_from(chosen);
    result.covariance = reported_cov;
    result.status = TrackStatus::kDegraded;
    result.reason = reasons;
    // A fit too weak to move the track that agrees with the belief leaves the
    // belief dead-reckoned: it joins (or starts) a stretch on the odometry
    // alone (CoastOptions). An image that contradicts the belief (inconsistent
    // with the odometry, or a rival as good) ends the stretch.
    const bool belief_stands = is_consistent && !ambiguous && from_odometry && !init && belief_stood();
    // Such a fit tells less than its own covariance says (corridor-600's far
    // end: 4 matches at 2-3 px put the image's pose 5-13 cm off while the
    // odometry held): the pose reported weighs it against the belief.
    if (icfg.enabled && icfg.report_weighed_weak_fit && weak && belief_stands && belief_held()) {
      const Rigid3 mean = filter_.WeighedMean(estimate, image_cov);
      result.world_from_cam = mean;
      result.attitude = AttitudeFromCamFromWorld(mean.Inverse());
      // Not the mean's own covariance: the belief may have drifted too, and
      // nothing says which of the two is off, so the image's widened to both
      // (with the mean's, 8 of g's 348 such frames lay beyond 3 sigma; with
      // this, none of the 149 of the five seed sets those 8 were in).
      result.covariance = WidenedTowards(image_cov, mean, {estimate, predicted});
      fig.position_sigma_m = filter_.PositionSigma(result.covariance);
      fig.rotation_sigma_deg = filter_.RotationSigmaDeg(result.covariance);
      AddReason(&result.reason, "the pose reported is the fit weighed against the odometry's belief");
    }
    state_.weakly_refused = belief_stands;
    if (!belief_stands) state_.coasted_frames = 0;
    state_.last_motion = Rigid3();
    state_.previous_fused = false;
    ++state_.consecutive_unfused;
    if (!noisy_fit_of_the_prediction) ++state_.unfused_doubtful;
  }
  state_.status = result.status;
  state_.consecutive_lost = 0;
  state_.reset_pending = false;
  if (fuse) {
    // The track took the frame: whatever an ambiguous relocalization left
    // is moot.
    state_.candidates.clear();
  } else {
    after_refusal();
  }
  return finish();
}

}  // namespace ulysse
