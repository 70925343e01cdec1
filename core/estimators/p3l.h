#pragma once
// M1: closed-form pose from three model lines and their three image segments
// (P3L, after Dhome, Richetin, Lapresté, Rives 1989). Each segment and the
// projection centre span an interpretation plane; the model line must lie in
// it after the pose. The rotation constraints give a polynomial of degree 8;
// the translation then follows linearly.
#include <array>
#include <string>
#include <vector>

#include "core/estimators/line_match.h"

namespace ulysse {

struct P3LProblem {
  std::array<Vector3, 3> points;         // a point on each model line, world frame
  std::array<Vector3, 3> directions;     // unit direction of each model line, world frame
  std::array<Vector3, 3> plane_normals;  // unit interpretation-plane normals, camera frame
};

P3LProblem MakeP3LProblem(const Camera& camera, const std::array<LineMatch, 3>& matches);

// PoseLib-style minimal solver: clears *cam_from_world, writes every real
// solution, returns their number. Returns -1 for a degenerate configuration
// (and says why in *degeneracy when given); no solution is written then.
int SolveP3L(const P3LProblem& problem, std::vector<Rigid3>* cam_from_world,
             std::string* degeneracy = nullptr);

// Tolerances of SolveP3L; the overload without options uses these defaults.
struct P3LOptions {
  // Two model directions closer than this angle (rad) are parallel: one
  // parallel pair is solved in closed form (p3l_parallel.h); three parallel
  // directions are degenerate.
  double min_direction_angle_rad = 1e-6;
  // |n1 . (n2 x n3)| below this: the interpretation planes (nearly) share a
  // line, the translation is not determined.
  double min_plane_triple_product = 1e-6;
  // Gauss-Newton steps on the three rotation constraints per solution.
  int polish_iterations = 2;
  // A solution whose rotation constraints |n_i . R v_i| stay above this
  // after polishing is dropped (spurious root of the eliminant).
  double max_constraint_residual = 1e-6;
};
int SolveP3L(const P3LProblem& problem, const P3LOptions& options,
             std::vector<Rigid3>* cam_from_world, std::string* degeneracy = nullptr);

// The paper's filters on an M1 solution.
struct P3LFilterOptions {
  bool require_in_front = true;   // the three edges in front of the camera
  bool require_visible = true;    // their projections intersect the image
  bool require_overlap = true;    // each projected edge overlaps its segment
  double min_overlap_fraction = 0.0;  // of the segment length, when overlap is required
};
bool PassesP3LFilters(const Camera& camera, const Rigid3& cam_from_world,
                      const std::array<LineMatch, 3>& matches, const P3LFilterOptions& options);

}  // namespace ulysse
