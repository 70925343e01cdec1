#pragma once
// The one synthetic line-pose problem generator, shared by the tests and the
// benchmarks of M1 (P3L) and M2 (line pose). PoseLib style: a random camera
// pose, random model edges in front of the camera and their projections as
// image segments. Like real detections, a segment covers only a random
// sub-piece of its edge (optionally a slightly longer piece, overshooting an
// end), may carry pixel noise, and a chosen fraction of the matches are
// outliers (the model edge paired with an unrelated image segment).
#include <optional>
#include <random>
#include <vector>

#include "core/estimators/line_match.h"

namespace ulysse {

// 640x480 pinhole, f = 500 px, principal point at the centre, no distortion.
Camera DefaultSyntheticCamera();

struct SyntheticLineOptions {
  int num_lines = 3;
  Camera camera = DefaultSyntheticCamera();
  // Fixed pose when given; otherwise a uniform random rotation and a camera
  // centre uniform in the cube [-scene_extent/2, scene_extent/2]^3 (world).
  std::optional<Rigid3> cam_from_world;
  double scene_extent = 10.0;

  // Depth range (camera z, metres) of both endpoints of every model edge.
  double min_depth = 2.0, max_depth = 8.0;
  // Model edge endpoints project at least this far inside the image.
  double image_margin_px = 10.0;
  // Minimum length of the projected model edge.
  double min_edge_px = 60.0;
  // Pairwise minimum angle between the model edge directions (inliers and
  // outliers alike), to keep the problem non-degenerate. Keep it small for
  // many lines (sampling fails past ~100 lines at 5 deg); 0 disables it.
  double min_direction_angle_deg = 5.0;

  // The segment is the projection of the edge piece [a, b] (edge parameter,
  // 0 at P1, 1 at P2) with b - a uniform in [min, max]_segment_fraction and
  // a, b within [-segment_overshoot, 1 + segment_overshoot].
  double min_segment_fraction = 0.5, max_segment_fraction = 1.0;
  double segment_overshoot = 0.0;
  // Minimum length of every segment, noise-free (also for outliers).
  double min_segment_px = 40.0;
  // Standard deviation (ideal pixels) of the Gaussian noise added to each
  // coordinate of each segment endpoint.
  double pixel_noise = 0.0;
  // Fraction of the matches (rounded) whose segment is replaced by a random
  // segment of the image, at random indices.
  double outlier_fraction = 0.0;
  // Swap s1/s2 with probability 1/2: detectors do not know the edge's order.
  bool random_segment_orientation = true;

  // Rejection-sampling budget per line; Error is thrown when exhausted
  // (options that cannot be met, e.g. min_edge_px larger than the image).
  int max_tries_per_line = 10000;
};

struct SyntheticLineProblem {
  Camera camera;
  Rigid3 cam_from_world;              // the truth
  std::vector<LineMatch> matches;     // edge_id = index; segments in ideal pixels
  std::vector<bool> inlier;           // false for the outliers
  std::vector<LineMatch> noise_free;  // same edges, noise-free inlier segments (outliers: as in matches)
};

// Throws ulysse::Error on invalid options or an exhausted sampling budget.
SyntheticLineProblem MakeSyntheticLineProblem(std::mt19937& rng,
                                              const SyntheticLineOptions& options = {});

// A uniform random rotation.
Eigen::Quaterniond RandomRotation(std::mt19937& rng);

}  // namespace ulysse
