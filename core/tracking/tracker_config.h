#pragma once
// Every threshold of the tracker, with the paper's defaults. Loaded from one
// YAML file (docs/formats.md, "tracker config"); unknown keys are errors.
#include <filesystem>
#include <string>

#include "core/features/detector.h"
#include "core/estimators/line_pose.h"
#include "core/tracking/face_border.h"
#include "core/tracking/motion_filter.h"

namespace YAML {
class Node;
}

namespace ulysse {

enum class PredictionMode { kOdometry, kConstantVelocity, kStatic };

// M3's matching conditions between a projected model edge (at the predicted
// pose) and an image segment, and the number of candidates kept per edge.
struct M3MatchOptions {
  double max_distance_px = 100;          // thdD: sum of the segment endpoints' distances
                                         // to the projected edge's support line
  double max_angle_deg = 15;             // thdA
  double min_length_px = 30;             // both the segment and the projected edge
  double max_gradient_angle_deg = 45;    // vs the gradient matched at the previous step
  double max_gradient_magnitude_ratio = 0.33;  // |m - m_prev| / m_prev
  int candidates_per_edge = 3;           // best scores kept per model edge
};

// Largest plausible motion between two steps (paper: planar robot).
struct MotionBounds {
  double rx_deg = 5, ry_deg = 20, rz_deg = 5;
  double tx_m = 1, ty_m = 0.15, tz_m = 1;
};

struct M3Options {
  M3MatchOptions match;
  MotionBounds bounds;              // planar motion (the paper's robot)
  // Free (6-DOF) motion: the planar bounds' largest rotation and translation
  // on every axis, since a hand-held or flying camera has no privileged axis.
  MotionBounds free_bounds{20, 20, 20, 1, 1, 1};
  double lost_bounds_scale = 2.0;   // bounds are widened by this factor after LOST
  int max_triplets = 400;           // triplets solved at most per step
  int max_edges = 16;               // edges (by best candidate score) that form triplets
  double min_line_angle_deg = 5;    // model lines closer than this are parallel; triplets of
                                    // three parallel lines are skipped (degenerate for M1)...
  double min_plane_triple_product = 0.02;  // ...and non-concurrent image lines (|n1.(n2 x n3)|)
  int early_stop_votes = 12;        // stop once the peak has this many votes...
  double early_stop_ratio = 2.0;    // ...and this many times the runner-up's
  // Accumulator cells (planar: Ry, Tx, Tz; free: all six).
  double bin_angle_deg = 2.0;
  double bin_translation_m = 0.1;
  // Scale awareness for small scenes: when > 0, the translation bin is
  // min(bin_translation_m, this fraction of the median depth of the visible
  // model) so that a 0.2 m object 0.5 m away gets cells of 15 mm, not 10 cm.
  double bin_translation_depth_fraction = 0.03;
};

struct M4Options {
  double max_distance_px = 8;        // endpoint-to-line distance for a match (per endpoint, mean)
  double max_angle_deg = 10;
  double min_length_px = 15;
  double min_overlap_fraction = 0.2;  // of the shorter of segment and projected edge
  // Coarse-to-fine: the first round accepts distances up to this many times
  // max_distance_px, each round shrinks the threshold until it reaches it.
  double coarse_distance_scale = 3.0;
  bool check_gradient = true;        // gradient similar to the previous step's match (M3's test)
  bool planar = true;                // planar M2 when the motion is planar (not on init)
  // Not in the paper: after the loop, matches whose residual exceeds
  // max(reject_residual_px, reject_median_scale * median residual) are dropped
  // and M2 runs once more (clutter lines caught within max_distance_px).
  // reject_residual_px 0 disables it.
  double reject_residual_px = 2.0;
  double reject_median_scale = 3.0;
  int iterations_per_round = 5;      // M2 iterations between re-matchings (paper: 5)
  int max_rounds = 10;               // safety cap; normally stops when the match count is stable
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_px = 2.0;
};

struct StatusThresholds {
  int min_matches_ok = 8;            // fewer: DEGRADED...
  double min_matched_fraction_ok = 0.75;  // ...unless this fraction of the visible edges matched
  int min_matches_ok_small = 6;      // ...and at least this many (a small object's few edges)
  double max_error_ok_px = 1.5;      // higher mean error: DEGRADED
  int min_matches_tracked = 4;       // fewer: LOST
  double max_error_tracked_px = 4.0; // higher: LOST
};

// What OK means (docs/architecture.md, "Integrity"): a pose is OK only when
// every figure below says it is within the bound (5 cm, 1 deg at site scale).
struct IntegrityOptions {
  bool enabled = true;               // false: the paper's statuses only (matches and error)
  // The pose's standard deviation (image and prediction fused; the image's
  // residual noise taken as at least pixel_sigma_floor): OK needs 3 sigma
  // within the bound.
  double max_position_sigma_m = 0.015;
  double max_rotation_sigma_deg = 0.3;
  // ...and the image alone must fix the position this well: the bound is 4
  // of its sigmas (a weakly observed image that merely follows the
  // prediction is not OK).
  double max_image_position_sigma_m = 0.0125;
  double pixel_sigma_floor = 1.5;
  // Consistency with the odometry (or constant velocity): the estimate's
  // Mahalanobis distance from the prediction must be under the chi-square
  // gate at this normal quantile (3.09: 99.9 %).
  double innovation_gate_z = 3.09;
  // Rivals: a clearly different pose (farther than rival_min_distance_m or
  // rival_min_angle_deg) that explains at least rival_ratio of the image
  // length the estimate explains, and that the prediction does not exclude,
  // makes the frame ambiguous.
  double rival_ratio = 0.85;
  double rival_min_distance_m = 0.15;
  double rival_min_angle_deg = 3.0;
  // The model's symmetries (core/scene/structure_symmetry.h) applied to the
  // estimate are rivals too, checked while the prediction does not exclude
  // them (their innovation under the gate).
  // Solution separation over the matches that are a choice between two
  // parallel lines (a stripe's sides, a border and its paint:
  // HasParallelTwin): the pose fitted without them must lie within
  // max_twin_shift_m and max_twin_shift_deg of the estimate for OK, else the
  // pose rests on those choices. Checked when at least min_twin_free_matches
  // matches are left (4: one more than a planar pose's 3 unknowns); with
  // fewer the frame is not OK, as nothing shows the pose would stand without
  // them (0 m: never).
  double max_twin_shift_m = 0.025;
  double max_twin_shift_deg = 0.5;
  int min_twin_free_matches = 4;
  // The same bound for the pose fitted without each of the leave_out_longest
  // longest matches in turn (a long line matched to a neighbouring edge has
  // no twin); checked with more than min_twin_free_matches matches (0: never).
  int leave_out_longest = 3;
  // ...and of the leave_out_strongest others that hold it most, by the
  // linearised fit (LeaveOneOutShifts): a near edge matched to a neighbouring
  // line moves the pose along a corridor without being among the longest
  // (corridor-560, frame 9: OK 7.6 cm off). 0: the longest only.
  int leave_out_strongest = 3;
  // A pose the image alone must hold (global localization, which no odometry
  // vets) is also fitted without each pair among the leave_out_pairs_among
  // matches that move it most alone (every match left out in turn then):
  // two wrong matches can pull a pose together where neither does alone (a
  // pillar's foot and its floor line matched to a tile joint, 5 cm off).
  // The same bound; 0: never. The tracker's poses keep 0 (the odometry vets
  // them, and 0.5 ms is their checks' budget); the relocalizer uses
  // relocalization.separation_pairs_among.
  int leave_out_pairs_among = 0;
  // Share of the visible edges matched, and of the image cells they reach.
  double min_coverage_ok = 0.3;
  double min_spread_ok = 0.25;
  // After a frame whose pose rested on its doubtful matches (solution
  // separation beyond the bound), OK needs three frames in a row that pass
  // instead of two (false: two, as before 2026-12-22).
  bool confirm_after_separation = true;
  // After a relocalization, this many consistent frames before OK.
  int confirm_frames = 2;
  // M2 weighs the prediction (odometry only) as a prior, so that a direction
  // the image leaves free follows the odometry (LinePoseOptions::prior).
  bool odometry_prior = true;
  double prior_pixel_sigma = 1.0;
  // ...and against the fit's own mean error, up to prior_max_pixel_sigma,
  // where fewer than prior_noise_max_matches lines fit worse than that
  // (M4RefineOptions; 0: never, as before 2026-12-24).
  int prior_noise_max_matches = 8;
  double prior_max_pixel_sigma = 3.0;
  // M3's pose is refined again with that prior where the image agrees with
  // the prediction (false: M3's pose without it, as before 2026-12-23; over
  // 13 seed sets of g successful frames 98.73 -> 99.12 %, runs under 97 %
  // 81 -> 52, wrong-OK 0 with both).
  bool m3_odometry_prior = true;
  // A frame refused only as too weak a fit (high error, few of the visible
  // edges) that agrees with a standing belief reports the belief (the
  // odometry's prediction) and the fit weighed by their information, its
  // covariance widened to cover both; false: the fit's pose, as before
  // 2026-12-24. The track goes on from the belief either way.
  bool report_weighed_weak_fit = true;
  // Uncertainty of a given first pose (Reset): position m, rotation deg.
  double reset_position_sigma_m = 0.05;
  double reset_rotation_sigma_deg = 2.0;
};

// Where a step looks for segments (core/tracking/detection_bands.h): while
// the prediction is trusted (the previous frame OK, nothing to confirm), only
// in bands around the model edges it puts in view; the whole image for M3,
// after LOST, for global localization, and on any frame whose rivals are
// checked or whose estimate from the bands is not accepted at once.
struct DetectionBandOptions {
  bool enabled = true;              // false: the whole image on every frame
  // A band's half width: M4's m4.max_distance_px plus this many standard
  // deviations of the prediction's uncertainty across the edge (the filter's
  // covariance projected into the image), at least min_half_width_px...
  double sigma_scale = 3.0;
  double min_half_width_px = 16.0;
  // ...the uncertainty term at most this many times the prediction's recent
  // error (LocalizerState::prediction_error_px): the filter's covariance is
  // the consistency gate's, and its constant-velocity floor (3 deg a step)
  // spans the whole image while constant velocity predicts a smooth motion
  // to a pixel or two. 0: the covariance alone.
  double observed_error_scale = 3.0;
  // Bands covering more of the image than this: the whole image (no gain,
  // and a prediction that uncertain is hardly "trusted").
  double max_coverage = 0.6;
  int tile_px = 8;                  // the mask's tiles (image pixels)
};

// When and how the tracker finds itself again (core/tracking/relocalizer.h).
struct RelocalizationOptions {
  // "inline": Step runs the global search itself when needed; "deferred":
  // Step only asks (StepResult::wants_relocalization) and the caller runs
  // Localizer::Relocalize on a frame and hands the answer back (the server,
  // off its workers); "off": never.
  std::string mode = "inline";
  int after_lost_frames = 2;         // consecutive LOST frames (then every frame while LOST)
  int after_unfused_frames = 2;      // consecutive frames whose estimate the checks refused (LOST
                                     // included), then again every as many frames
  // A frame refused only as too noisy (consistent, not ambiguous) whose fit
  // matches at least this share of the visible edges supports the belief and
  // does not count in after_unfused_frames (kidnaps' refused fits matched
  // 4-27 %; paint beside a few edges gave 69-73 %). Above 1: every one counts.
  double supporting_coverage = 0.5;
  // Global localization's score: the image length a pose explains times the
  // share of its visible model length explained to this power (0: the
  // length alone). A pose that explains the same segments while predicting
  // edges the image lacks is the worse one; below 1, as some modelled edges
  // are hidden by what the model lacks.
  double precision_exponent = 0.5;
  // A copy of the winner under one of the model's symmetries with this share
  // of its score makes the answer AMBIGUOUS: the score can favour the wrong
  // copy of a nearly symmetric site, the edges that tell the copies apart
  // being few, or missing from a partial model whose missing end looks like
  // the modelled one (warehouse-539: wrong winners, the truth's half-turn
  // copy, with the truth at 0.56-0.73 of their score; 0.75 let 7 of 144
  // frames of seeds 539-544 be OK 3.8-6.6 m off). Half, as the tracker's
  // test of a pose against its copies (Localizer, unverified poses).
  double symmetric_ambiguity_ratio = 0.5;
  // An ambiguous relocalization's candidate that explained the most of the
  // image on each of its first this many frames (and since) is adopted without
  // waiting for 4 times its rivals' evidence, provided the search kept every
  // pose that explained the image about as well: among a truncated set (a
  // warehouse's periodic copies) every candidate may be wrong, and one of them
  // leads all the same. 0: only the evidence ratio decides.
  int candidate_lead_frames = 3;
  // The candidate that leads (or is the last left) is adopted only once it
  // fits the frame as an OK pose must: its mean error at most
  // status.max_error_ok_px over at least integrity.min_coverage_ok of the
  // visible edges (false: whatever its fit, as before 2026-12-23).
  bool adopt_fitting_only = true;
  // A global localization is OK only if the winner stays within the
  // integrity's separation bound (max_twin_shift_m / _deg) when fitted
  // without its twin matches, without each match, and without each pair
  // among the this many matches that move it most (IntegrityOptions::
  // leave_out_pairs_among). 0: none of these refits.
  int separation_pairs_among = 6;
};

// Dead reckoning through a view that holds too few of the model's edges to
// fix the pose (a blank wall, a box in front of the camera, the model's end;
// M4 under status.min_matches_tracked, or a few matches fitted over
// status.max_error_tracked_px):
// while what little the belief puts in view agrees with the image, the frame
// is DEGRADED at the belief moved by the odometry instead of LOST. The
// stretch searches as LOST frames do; only a unique answer, or candidates
// that show a place and exclude the belief, end it (AcceptRelocalization).
// An image that shows what the belief does not (many predicted edges, few of
// them matched: a kidnap) is LOST as before.
struct CoastOptions {
  int max_frames = 15;               // dead-reckoned frames in a stretch (0: never; LOST at once)
  int max_visible_edges = 12;        // the belief must put fewer model edges than this in view...
  double min_matched_fraction = 0.2; // ...and the image must show this share of them
  double max_position_sigma_m = 0.3; // the belief's sigma after the odometry's step, at most
};

struct TrackerConfig {
  DetectorOptions detector;
  PredictionMode prediction = PredictionMode::kOdometry;  // falls back to constant velocity
                                                          // when a frame has no odometry
  // "prediction-first": M4 straight from the prediction, M3 only when that is
  // not consistent; "m3": always the paper's M3 then M4.
  std::string strategy = "prediction-first";
  M3Options m3;
  M4Options m4;
  FaceBorderOptions face_border;     // M4 refuses lines inside a face for its border edge
  StatusThresholds status;
  IntegrityOptions integrity;
  OdometryErrorModel odometry;
  ConstantVelocityModel constant_velocity;
  RelocalizationOptions relocalization;
  CoastOptions coast;
  DetectionBandOptions bands;
};

// Overrides fields of *config from a YAML mapping (same keys as the file).
// Throws ulysse::Error naming the key on unknown keys or bad values.
void ApplyTrackerConfig(const YAML::Node& node, const std::string& where, TrackerConfig* config);
TrackerConfig LoadTrackerConfig(const std::filesystem::path& path);
// The full config as YAML text (every key with its value): `ulysse track
// --print-config`, and the documentation of the defaults.
std::string TrackerConfigToYaml(const TrackerConfig& config);

}  // namespace ulysse
