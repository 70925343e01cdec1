#pragma once
// Global localization: the pose from one image, the model and the camera,
// with no prior on where the camera is.
//  - planar motion: the camera's height and tilt are known (CameraLevel);
//    position on the floor and heading are searched over the whole site. Image
//    segments through the vertical vanishing point are images of vertical
//    model edges; each (segment, vertical edge) pair puts the camera on a ray
//    from the edge for every heading, bounded by the segment's extent; a vote
//    over (x, z, heading) finds where many rays meet;
//  - free motion (6 DOF, an object such as teabox-blender): M1 on triplets of
//    the longest segments against triplets of model edges, every solution
//    scored by an oriented distance transform of the segments.
// The best hypotheses are refined by M4 and scored by the image length they
// explain; when two clearly different poses explain the image alike (a
// symmetric object, a repetitive site) the answer is AMBIGUOUS with the
// candidates, never a guess.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/sequence.h"
#include "core/scene/site_model.h"
#include "core/scene/structure_symmetry.h"
#include "core/tracking/frame_evidence.h"
#include "core/tracking/motion_spec.h"
#include "core/tracking/solution_separation.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

struct M4Outcome;

// The camera's height along `up` (world, metres) and its orientation in its
// level frame (x right, y = -up, z forward horizontal): all of a planar
// robot's camera pose but the position on the floor and the heading.
struct CameraLevel {
  double height_m = 0;
  Eigen::Quaterniond level_from_cam = Eigen::Quaterniond::Identity();
};
// From a camera pose (its height and tilt only; its position and heading are
// dropped).
CameraLevel LevelOfPose(const Rigid3& world_from_cam, const Vector3& up);
// From the camera's mount, robot_from_cam with the robot frame on the floor
// and its y axis up.
CameraLevel LevelOfMount(const Rigid3& robot_from_cam);
// A sequence's camera level: from its camera mount (robot_from_cam), else
// from its initial pose's height and tilt; none without either.
std::optional<CameraLevel> CameraLevelOfSequence(const Sequence& sequence);
// world_from_cam of a level camera at floor position `centre` (its height is
// replaced by the level's) and heading (degrees: 0 looks along the level
// frame's reference direction, > 0 turns towards +x for up = +y).
Rigid3 PoseFromLevel(const CameraLevel& level, const Vector3& up, const Vector3& centre, double heading_deg);
// `world_from_cam` with its height and tilt replaced by the level's (its
// floor position and heading kept).
Rigid3 WithLevel(const Rigid3& world_from_cam, const CameraLevel& level, const Vector3& up);

enum class RelocalizeStatus { kOk, kAmbiguous, kFailed };
const char* ToString(RelocalizeStatus status);

// How well a pose explains the image: the image length its visible model
// edges explain, times the share of the visible model length explained to
// the power `precision_exponent`. A pose that explains the same segments as
// another while predicting edges the image does not have (an aisle that goes
// on, a wall that is not there) is the worse explanation; the exponent is
// below 1 because some modelled edges are hidden by what the model lacks.
double ExplanationScore(double support_px, double visible_length_px, double precision_exponent);

struct PoseHypothesis {
  Rigid3 world_from_cam;
  double score = 0;         // ExplanationScore: what ranks hypotheses and decides ambiguity
  double support_px = 0;    // image length of model edges explained (M4, residual <= 3 px)
  int matches = 0;
  double mean_error_px = 0;
  double coverage = 0;      // matched / visible edges
  double visible_length_px = 0;  // projected length of the visible model (pieces >= min length)
  int votes = 0;            // of the coarse search (planar: tenths of weighted votes)
};

// A refined pose's figures and score (all zero if M4 found no pose).
PoseHypothesis HypothesisOf(const M4Outcome& refined, double precision_exponent);

struct RelocalizeOptions {
  // Hypotheses refined by M4 (best votes / scores first).
  int max_refined = 24;
  // Planar search.
  double heading_step_deg = 1.5;
  double cell_m = 0.08;                // floor cells of the vote
  double vertical_tolerance_deg = 1.5; // a segment this close to the vertical vanishing direction is vertical
  double min_vertical_length_px = 15;  // a hall's far uprights are 15-25 px long (25 missed some views)
  int max_vertical_segments = 40;      // the longest
  double max_range_m = 25;
  double min_votes = 3.0;              // weighted votes of the segments meeting in a cell
  // Free search.
  int free_segments = 10;              // the longest segments form the triplets
  double free_time_budget_ms = 2500;
  // The answer.
  double ambiguity_ratio = 0.85;       // a distinct rival with this share of the winner's score
  // The score's precision exponent and the share a symmetric copy of the
  // winner needs to make it ambiguous are the tracker config's
  // (relocalization.precision_exponent, .symmetric_ambiguity_ratio).
  double distinct_distance_m = 0.15;   // hypotheses farther apart than this or...
  double distinct_angle_deg = 3.0;     // ...this are distinct
  double min_support_ratio = 0.35;     // winner's support / visible length, for OK
  int min_matches = 8;
  double max_error_px = 1.0;
};

struct RelocalizeResult {
  RelocalizeStatus status = RelocalizeStatus::kFailed;
  std::string reason;                   // why AMBIGUOUS or FAILED (or what decided OK)
  Rigid3 world_from_cam;                // the winner (also when AMBIGUOUS: the best)
  Matrix6 covariance = Matrix6::Zero(); // the winner's image covariance (ROS order)
  std::vector<PoseHypothesis> hypotheses;  // refined and distinct, best first
  // FAILED only because the image fixes the winner too loosely (its sigma
  // over the OK bounds) while no rival or symmetric copy comes close: the
  // tracker takes it as a candidate and checks it over the next frames.
  bool only_imprecise = false;
  double runner_up_ratio = 0;           // the best distinct rival's score / the winner's
  double symmetric_ratio = 0;           // the best symmetric copy's score / the winner's
  // The winner fitted again without its doubtful matches (computed when it
  // is otherwise OK and unique): beyond the bound, FAILED.
  SolutionSeparation separation;
  int segments = 0, vertical_segments = 0, votes = 0;
  double time_ms = 0;
};

class Relocalizer {
 public:
  Relocalizer(std::shared_ptr<const SiteModel> model, Camera camera, MotionSpec motion,
              std::optional<CameraLevel> level, TrackerConfig config, RelocalizeOptions options = {});

  // Empty when the search can run; else why not (planar motion without a
  // camera level, say).
  std::optional<std::string> Check() const;

  // The global search on one frame's segments (ideal pixels, gradients
  // measured). Thread-safe: nothing is modified.
  RelocalizeResult Run(const FrameEvidence& evidence) const;
  // The same on segments alone (the model and camera are the relocalizer's).
  RelocalizeResult Run(std::vector<Segment> segments) const;

 private:
  struct VerticalLine {  // a vertical model edge: floor position (e1, e2) and span along up
    Vector2 floor;
    double low = 0, high = 0;
    // Floor normals of the faces it bounds: it is seen only from in front of
    // one of them (none: a free line, seen from everywhere).
    std::vector<Vector2> face_normals;
  };
  std::vector<PoseHypothesis> PlanarCandidates(const FrameEvidence& evidence, RelocalizeResult* result) const;
  std::vector<PoseHypothesis> FreeCandidates(const FrameEvidence& evidence, RelocalizeResult* result) const;
  PoseHypothesis Hypothesis(const M4Outcome& refined) const;

  std::shared_ptr<const SiteModel> model_;
  Camera camera_;
  MotionSpec motion_;
  std::optional<CameraLevel> level_;
  TrackerConfig config_;
  RelocalizeOptions options_;
  std::vector<VerticalLine> verticals_;
  std::vector<StructureSymmetry> symmetries_;  // the winner's images under them are its rivals
  Vector3 site_min_ = Vector3::Zero(), site_max_ = Vector3::Zero();
};

}  // namespace ulysse
