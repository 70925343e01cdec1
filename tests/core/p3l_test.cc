#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "core/base/error.h"
#include "core/estimators/p3l.h"
#include "core/estimators/p3l_polynomial.h"
#include "core/estimators/synthetic_lines.h"

namespace ulysse {
namespace {

std::array<LineMatch, 3> FirstThree(const std::vector<LineMatch>& m) { return {m[0], m[1], m[2]}; }

// max(||R - R_true||_F / 3, ||t - t_true|| / ||t_true||) of the closest solution.
double BestRelativeError(const std::vector<Rigid3>& solutions, const Rigid3& truth) {
  double best = std::numeric_limits<double>::infinity();
  const Matrix3 R_true = truth.RotationMatrix();
  for (const Rigid3& s : solutions) {
    const double e_r = (s.RotationMatrix() - R_true).norm() / 3;
    const double e_t = (s.translation - truth.translation).norm() / truth.translation.norm();
    best = std::min(best, std::max(e_r, e_t));
  }
  return best;
}

// ---------------------------------------------------------------- generator

TEST(SyntheticLines, NoiseFreeInliersAreExactAndSegmentsValid) {
  std::mt19937 rng(11);
  SyntheticLineOptions o;
  o.num_lines = 40;
  o.outlier_fraction = 0.25;
  o.pixel_noise = 1.0;
  o.segment_overshoot = 0.1;
  o.min_segment_fraction = 0.3;
  const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, o);
  ASSERT_EQ(p.matches.size(), 40u);
  ASSERT_EQ(p.noise_free.size(), 40u);
  ASSERT_EQ(p.inlier.size(), 40u);
  EXPECT_EQ(std::count(p.inlier.begin(), p.inlier.end(), false), 10);
  int noisy = 0;
  for (size_t i = 0; i < p.matches.size(); ++i) {
    const LineMatch& m = p.matches[i];
    EXPECT_EQ(m.edge_id, static_cast<int>(i));
    for (const Vector3& P : {m.P1, m.P2}) {
      const Vector3 X = p.cam_from_world * P;
      EXPECT_GE(X.z(), o.min_depth - 1e-9);
      EXPECT_LE(X.z(), o.max_depth + 1e-9);
      EXPECT_TRUE(p.camera.InImage(p.camera.ProjectIdeal(X), -o.image_margin_px + 1e-9));
    }
    EXPECT_GE((p.noise_free[i].s1 - p.noise_free[i].s2).norm(), o.min_segment_px - 1e-9);
    EXPECT_EQ(m.P1, p.noise_free[i].P1);
    if (p.inlier[i]) {
      EXPECT_LT(EndpointLineDistances(p.camera, p.cam_from_world, p.noise_free[i]).maxCoeff(), 1e-9);
      noisy += (m.s1 - p.noise_free[i].s1).norm() > 1e-3;
    } else {
      EXPECT_EQ(m.s1, p.noise_free[i].s1);
    }
  }
  EXPECT_GT(noisy, 20);  // 30 inliers with sigma = 1 px
}

TEST(SyntheticLines, SegmentsCoverOnlyPartOfTheEdge) {
  std::mt19937 rng(12);
  SyntheticLineOptions o;
  o.num_lines = 200;
  o.min_direction_angle_deg = 0;
  o.min_segment_fraction = 0.4;
  o.max_segment_fraction = 0.7;
  const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, o);
  for (const LineMatch& m : p.matches) {
    const double edge_px = (p.camera.ProjectIdeal(p.cam_from_world * m.P1) -
                            p.camera.ProjectIdeal(p.cam_from_world * m.P2)).norm();
    EXPECT_LT((m.s1 - m.s2).norm(), edge_px - 1e-6);
  }
}

TEST(SyntheticLines, FixedPoseAndInvalidOptions) {
  std::mt19937 rng(13);
  SyntheticLineOptions o;
  o.cam_from_world = Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Vector3::UnitY())),
                            Vector3(1, 2, 3));
  const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, o);
  EXPECT_LT(RotationDistanceDeg(p.cam_from_world, *o.cam_from_world), 1e-12);
  SyntheticLineOptions bad;
  bad.min_edge_px = 5000;  // larger than the image
  bad.max_tries_per_line = 100;
  EXPECT_THROW(MakeSyntheticLineProblem(rng, bad), Error);
  bad = {};
  bad.min_depth = -1;
  EXPECT_THROW(MakeSyntheticLineProblem(rng, bad), Error);
}

// ------------------------------------------------------------- root finder

TEST(P3LPolynomial, FindsKnownRootsInInterval) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 500; ++trial) {
    // prod (x - r_k), k < 8, with distinct roots at least 1e-3 apart.
    double r[8];
    for (int k = 0; k < 8; ++k) {
      bool ok;
      do {
        r[k] = u(rng);
        ok = true;
        for (int j = 0; j < k; ++j) ok &= std::abs(r[k] - r[j]) > 1e-3;
      } while (!ok);
    }
    double c[9] = {1, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int k = 0; k < 8; ++k) {
      for (int i = k + 1; i >= 0; --i) c[i] = (i > 0 ? c[i - 1] : 0) - r[k] * c[i];
    }
    std::vector<double> expected;
    for (double x : r) {
      if (x >= -1 && x <= 1) expected.push_back(x);
    }
    std::sort(expected.begin(), expected.end());
    double found[8];
    const int n = RealPolynomialRoots(c, 8, -1, 1, found);
    ASSERT_EQ(n, static_cast<int>(expected.size())) << "trial " << trial;
    for (int i = 0; i < n; ++i) EXPECT_NEAR(found[i], expected[i], 1e-9);
  }
}

TEST(P3LPolynomial, NoRealRootsAndDegenerateInput) {
  const double positive[9] = {1, 0, 1, 0, 1, 0, 1, 0, 1};  // sum of even powers
  double roots[8];
  EXPECT_EQ(RealPolynomialRoots(positive, 8, -1, 1, roots), 0);
  const double zero[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(RealPolynomialRoots(zero, 8, -1, 1, roots), 0);
  // Vanishing leading coefficients: x^2 - 0.25, written with degree 8.
  const double quadratic[9] = {-0.25, 0, 1, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(RealPolynomialRoots(quadratic, 8, -1, 1, roots), 2);
  EXPECT_NEAR(roots[0], -0.5, 1e-14);
  EXPECT_NEAR(roots[1], 0.5, 1e-14);
  // A double root: (x - 0.3)^2 (x + 0.6).
  const double dbl[4] = {0.054, -0.27, 0, 1};
  ASSERT_EQ(RealPolynomialRoots(dbl, 3, -1, 1, roots), 2);
  EXPECT_NEAR(roots[0], -0.6, 1e-12);
  EXPECT_NEAR(roots[1], 0.3, 1e-6);
}

// ------------------------------------------------------------------- solver

TEST(P3L, TruePoseAmongSolutionsOn10000RandomConfigurations) {
  std::mt19937 rng(31);
  const SyntheticLineOptions o;  // 3 lines, noise-free, depths 2..8 m
  constexpr int kTrials = 10000;
  int successes = 0, degenerate = 0;
  std::map<int, int> histogram;
  std::vector<Rigid3> solutions;
  double worst_residual = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, o);
    const std::array<LineMatch, 3> matches = FirstThree(p.matches);
    const P3LProblem problem = MakeP3LProblem(p.camera, matches);
    const int n = SolveP3L(problem, &solutions);
    if (n < 0) {
      ++degenerate;
      continue;
    }
    ASSERT_EQ(n, static_cast<int>(solutions.size()));
    ASSERT_LE(n, 8);
    ++histogram[n];
    // Every solution puts every model line in its interpretation plane.
    for (const Rigid3& s : solutions) {
      for (int i = 0; i < 3; ++i) {
        for (const Vector3& P : {matches[i].P1, matches[i].P2}) {
          const double r = problem.plane_normals[i].dot(s * P) / (1 + (s * P).norm());
          worst_residual = std::max(worst_residual, std::abs(r));
        }
      }
    }
    successes += BestRelativeError(solutions, p.cam_from_world) < 1e-6;
  }
  const double rate = static_cast<double>(successes) / kTrials;
  std::printf("P3L: true pose found (relative error < 1e-6) in %d / %d = %.2f%%; degenerate %d\n",
              successes, kTrials, 100 * rate, degenerate);
  std::printf("P3L: number of real solutions:");
  for (const auto& [k, count] : histogram) std::printf("  %d: %d", k, count);
  std::printf("\nP3L: worst relative plane residual of any solution %.2e\n", worst_residual);
  EXPECT_GE(rate, 0.995);
  EXPECT_EQ(degenerate, 0);
  EXPECT_LT(worst_residual, 1e-8);
  for (const auto& [k, count] : histogram) EXPECT_EQ(k % 2, 0) << count << " with " << k;
}

TEST(P3L, ResultDoesNotDependOnTheOrderOfTheLines) {
  std::mt19937 rng(32);
  std::vector<Rigid3> solutions;
  int found = 0;
  const int kTrials = 300;
  for (int trial = 0; trial < kTrials; ++trial) {
    const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, {});
    std::array<int, 3> perm{0, 1, 2};
    int n_first = -2;
    bool all = true;
    do {
      const std::array<LineMatch, 3> m{p.matches[perm[0]], p.matches[perm[1]], p.matches[perm[2]]};
      const int n = SolveP3L(MakeP3LProblem(p.camera, m), &solutions);
      if (n_first == -2) n_first = n;
      all &= BestRelativeError(solutions, p.cam_from_world) < 1e-6;
    } while (std::next_permutation(perm.begin(), perm.end()));
    found += all;
  }
  EXPECT_GE(found, kTrials * 0.98);
}

// Three mutually orthogonal, non-concurrent edges (a box, the common case of
// real sites): every line is orthogonal to the reference line, the special
// path of the solver.
TEST(P3L, OrthogonalEdgesOfABox) {
  std::mt19937 rng(34);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const Camera cam = DefaultSyntheticCamera();
  std::vector<Rigid3> solutions;
  int found = 0;
  const int kTrials = 1000;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Rigid3 world_from_cam(RandomRotation(rng), Vector3(u(rng), u(rng), u(rng)));
    const Rigid3 cam_from_world = world_from_cam.Inverse();
    const Vector3 centre = world_from_cam * Vector3(0, 0, 1);
    const Vector3 offset[3] = {{0, 0.075, 0.05}, {0.1, 0, -0.05}, {-0.1, -0.075, 0}};
    const Vector3 half[3] = {{0.1, 0, 0}, {0, 0.075, 0}, {0, 0, 0.05}};
    std::array<LineMatch, 3> m;
    for (int i = 0; i < 3; ++i) {
      m[i].P1 = centre + offset[i] - half[i];
      m[i].P2 = centre + offset[i] + half[i];
      m[i].s1 = cam.ProjectIdeal(cam_from_world * m[i].P1);
      m[i].s2 = cam.ProjectIdeal(cam_from_world * m[i].P2);
    }
    ASSERT_GE(SolveP3L(MakeP3LProblem(cam, m), &solutions), 1);
    found += BestRelativeError(solutions, cam_from_world) < 1e-6;
  }
  EXPECT_GE(found, kTrials * 0.995);
}

// Two parallel edges and a third (a door jamb pair and a lintel): solved in
// closed form, the truth among the solutions.
TEST(P3L, TwoParallelEdgesAndAThird) {
  std::mt19937 rng(35);
  std::uniform_real_distribution<double> u(-1, 1);
  const Camera cam = DefaultSyntheticCamera();
  std::vector<Rigid3> solutions;
  int found = 0, solved = 0;
  const int kTrials = 2000;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Rigid3 world_from_cam(RandomRotation(rng), Vector3(u(rng), u(rng), u(rng)));
    const Rigid3 cam_from_world = world_from_cam.Inverse();
    // Lines placed in front of the camera, in the camera frame, then mapped to the world.
    auto in_front = [&](double depth) {
      return world_from_cam * Vector3(0.6 * u(rng), 0.5 * u(rng), depth + 0.5 * u(rng));
    };
    const Vector3 shared = Vector3(u(rng), u(rng), u(rng)).normalized();
    Vector3 other = Vector3(u(rng), u(rng), u(rng)).normalized();
    if (other.cross(shared).norm() < 0.2) other = shared.unitOrthogonal();
    const Vector3 dirs[3] = {shared, shared, other};
    std::array<LineMatch, 3> m;
    for (int i = 0; i < 3; ++i) {
      const Vector3 c = in_front(4.0);
      m[i].P1 = c - 0.5 * dirs[i];
      m[i].P2 = c + 0.5 * dirs[i];
      m[i].s1 = cam.ProjectIdeal(cam_from_world * m[i].P1);
      m[i].s2 = cam.ProjectIdeal(cam_from_world * m[i].P2);
    }
    const int n = SolveP3L(MakeP3LProblem(cam, m), &solutions);
    if (n < 0) continue;  // e.g. both parallel lines on (nearly) one image line
    ++solved;
    EXPECT_LE(n, 4);
    found += BestRelativeError(solutions, cam_from_world) < 1e-6;
  }
  std::printf("P3L two parallel: truth found in %d of %d solved (%d trials)\n", found, solved, kTrials);
  EXPECT_GE(solved, kTrials * 0.99);
  EXPECT_GE(found, solved * 0.995);
}

TEST(P3L, NoisySegmentsGiveAPoseNearTheTruth) {
  std::mt19937 rng(33);
  SyntheticLineOptions o;
  o.pixel_noise = 0.5;
  std::vector<Rigid3> solutions;
  // A minimal solver amplifies noise, strongly near degenerate geometry:
  // measured 0.6 deg median, 1.5 deg at the 75th percentile.
  int close = 0, roughly = 0;
  const int kTrials = 1000;
  for (int trial = 0; trial < kTrials; ++trial) {
    const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, o);
    const int n = SolveP3L(MakeP3LProblem(p.camera, FirstThree(p.matches)), &solutions);
    if (n <= 0) continue;
    double best = 1e9;
    for (const Rigid3& s : solutions) best = std::min(best, RotationDistanceDeg(s, p.cam_from_world));
    close += best < 2.0;
    roughly += best < 10.0;
  }
  std::printf("P3L: 0.5 px noise: rotation within 2 deg in %d / %d, within 10 deg in %d\n", close,
              kTrials, roughly);
  EXPECT_GE(close, kTrials * 0.75);
  EXPECT_GE(roughly, kTrials * 0.9);
}

TEST(P3L, DegenerateConfigurationsReturnMinusOne) {
  const Camera cam = DefaultSyntheticCamera();
  auto match = [&](const Vector3& P1, const Vector3& P2) {
    LineMatch m;
    m.P1 = P1;
    m.P2 = P2;
    m.s1 = cam.ProjectIdeal(P1);
    m.s2 = cam.ProjectIdeal(P2);
    return m;
  };
  std::vector<Rigid3> solutions{Rigid3()};
  std::string why;
  auto expect_degenerate = [&](const std::array<LineMatch, 3>& m, const char* what) {
    solutions.assign(2, Rigid3());
    EXPECT_EQ(SolveP3L(MakeP3LProblem(cam, m), &solutions, &why), -1) << what;
    EXPECT_TRUE(solutions.empty()) << what;
    EXPECT_FALSE(why.empty()) << what;
  };

  // Three parallel model edges: the rotation about their direction is free.
  expect_degenerate({match({-1, 0, 4}, {1, 0, 4}), match({-1, 1, 5}, {1, 1, 5}),
                     match({-1, -1, 3}, {1, -1, 3})},
                    "parallel");
  EXPECT_NE(why.find("parallel"), std::string::npos);

  // Two parallel edges on one image line: their common direction is unknown.
  expect_degenerate({match({-1, 0, 4}, {1, 0, 4}), match({-1, 0, 6}, {1, 0, 6}),
                     match({0, -1, 3}, {0.5, 1, 6})},
                    "parallel on one image line");
  // (the planes coincide, so the translation check reports it first)
  EXPECT_NE(why.find("line"), std::string::npos);

  // Three edges through a common point (a corner): concurrent image lines, the
  // interpretation planes share the ray to the corner.
  const Vector3 X0(0.2, -0.1, 4);
  const Vector3 d3(0.3, 0.4, 1);
  expect_degenerate({match(X0 + Vector3(0.2, 0, 0), X0 + Vector3(1, 0, 0)),
                     match(X0 + Vector3(0, 0.2, 0), X0 + Vector3(0, 1, 0)),
                     match(X0 + 0.2 * d3, X0 + d3)},
                    "corner");
  EXPECT_NE(why.find("share a line"), std::string::npos);

  // Three edges in one plane through the projection centre: one image line.
  expect_degenerate({match({-1, 0, 4}, {1, 0, 5}), match({-1, 0, 6}, {0.5, 0, 3}),
                     match({0.3, 0, 2}, {0.2, 0, 7})},
                    "coplanar with the centre");

  // Zero-length segment and zero-length edge.
  LineMatch point_segment = match({-1, 0, 4}, {1, 0.2, 5});
  point_segment.s2 = point_segment.s1;
  expect_degenerate({point_segment, match({-1, 1, 5}, {1, -1, 5}), match({0, -1, 3}, {0.5, 1, 6})},
                    "zero segment");
  LineMatch point_edge = match({-1, 0, 4}, {1, 0.2, 5});
  point_edge.P2 = point_edge.P1;
  expect_degenerate({point_edge, match({-1, 1, 5}, {1, -1, 5}), match({0, -1, 3}, {0.5, 1, 6})},
                    "zero edge");

  // Non-finite input.
  LineMatch nan_match = match({-1, 0, 4}, {1, 0.2, 5});
  nan_match.P1.x() = std::nan("");
  expect_degenerate({nan_match, match({-1, 1, 5}, {1, -1, 5}), match({0, -1, 3}, {0.5, 1, 6})},
                    "nan");

  // Three directions within the tolerance given in the options count as parallel.
  P3LOptions strict;
  strict.min_direction_angle_rad = Deg2Rad(2);
  const std::array<LineMatch, 3> three_near_parallel{match({-1, 0, 4}, {1, 0, 4}),
                                                     match({-1, 1, 5}, {1, 1.03, 5}),
                                                     match({-1, -1, 3}, {1, -0.98, 3})};
  EXPECT_EQ(SolveP3L(MakeP3LProblem(cam, three_near_parallel), strict, &solutions, &why), -1);
  EXPECT_GE(SolveP3L(MakeP3LProblem(cam, three_near_parallel), &solutions, &why), 0);
  // Two nearly parallel: the general solver finds the truth exactly.
  const std::array<LineMatch, 3> near_parallel{match({-1, 0, 4}, {1, 0, 4}),
                                               match({-1, 1, 5}, {1, 1.03, 5}),
                                               match({0, -1, 3}, {0.5, 1, 6})};
  EXPECT_GE(SolveP3L(MakeP3LProblem(cam, near_parallel), &solutions, &why), 0);
  EXPECT_TRUE(why.empty());
  double best = 1e9;  // the truth is the identity, with a zero translation
  for (const Rigid3& s : solutions) {
    best = std::min(best, (s.RotationMatrix() - Matrix3::Identity()).norm() + s.translation.norm());
  }
  EXPECT_LT(best, 1e-6);
}

// ------------------------------------------------------------------ filters

TEST(P3LFilters, AcceptTheTruthAndRejectAPoseBehindTheCamera) {
  std::mt19937 rng(41);
  const P3LFilterOptions filters;
  int behind_solutions = 0, truth_passed = 0;
  std::vector<Rigid3> solutions;
  const int kTrials = 500;
  for (int trial = 0; trial < kTrials; ++trial) {
    const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, {});
    const std::array<LineMatch, 3> m = FirstThree(p.matches);
    truth_passed += PassesP3LFilters(p.camera, p.cam_from_world, m, filters);
    // The same pose turned by pi about the camera's y axis: the scene is behind.
    const Rigid3 turn(Matrix3(AxisAngle(Vector3::UnitY(), M_PI)), Vector3::Zero());
    EXPECT_FALSE(PassesP3LFilters(p.camera, turn * p.cam_from_world, m, filters));
    P3LFilterOptions front_only;
    front_only.require_visible = front_only.require_overlap = false;
    EXPECT_FALSE(PassesP3LFilters(p.camera, turn * p.cam_from_world, m, front_only));

    // Solutions with an edge entirely behind the camera never pass.
    SolveP3L(MakeP3LProblem(p.camera, m), &solutions);
    for (const Rigid3& s : solutions) {
      bool edge_behind = false;
      for (const LineMatch& l : m) edge_behind |= (s * l.P1).z() <= 0 && (s * l.P2).z() <= 0;
      if (!edge_behind) continue;
      ++behind_solutions;
      EXPECT_FALSE(PassesP3LFilters(p.camera, s, m, filters));
    }
  }
  EXPECT_EQ(truth_passed, kTrials);
  EXPECT_GT(behind_solutions, 0);  // P3L does produce such solutions
}

TEST(P3LFilters, OverlapAndVisibility) {
  std::mt19937 rng(42);
  SyntheticLineOptions o;
  o.min_segment_fraction = o.max_segment_fraction = 0.5;
  o.random_segment_orientation = false;
  const SyntheticLineProblem p = MakeSyntheticLineProblem(rng, o);
  std::array<LineMatch, 3> m = FirstThree(p.matches);
  P3LFilterOptions filters;
  EXPECT_TRUE(PassesP3LFilters(p.camera, p.cam_from_world, m, filters));
  filters.min_overlap_fraction = 0.99;
  EXPECT_TRUE(PassesP3LFilters(p.camera, p.cam_from_world, m, filters));

  // Slide the first segment along its line past the end of the projected edge.
  const Vector2 q1 = p.camera.ProjectIdeal(p.cam_from_world * m[0].P1);
  const Vector2 q2 = p.camera.ProjectIdeal(p.cam_from_world * m[0].P2);
  const Vector2 shift = (q2 - q1) * 1.6;
  m[0].s1 += shift;
  m[0].s2 += shift;
  filters.min_overlap_fraction = 0;
  EXPECT_FALSE(PassesP3LFilters(p.camera, p.cam_from_world, m, filters));
  filters.require_overlap = false;
  EXPECT_TRUE(PassesP3LFilters(p.camera, p.cam_from_world, m, filters));

  // Half overlap: a segment on the projected edge's line covering [0.75, 1.25]
  // of the edge overlaps it over half its length: passes 0.3, fails 0.7.
  m = FirstThree(p.matches);
  m[0].s1 = q1 + 0.75 * (q2 - q1);
  m[0].s2 = q1 + 1.25 * (q2 - q1);
  filters.require_overlap = true;
  filters.min_overlap_fraction = 0.3;
  EXPECT_TRUE(PassesP3LFilters(p.camera, p.cam_from_world, m, filters));
  filters.min_overlap_fraction = 0.7;
  EXPECT_FALSE(PassesP3LFilters(p.camera, p.cam_from_world, m, filters));

  // Edges projecting outside the image: shift the camera sideways by 100 m.
  Rigid3 away = p.cam_from_world;
  away.translation += Vector3(100, 0, 0);
  filters = {};
  filters.require_overlap = false;
  EXPECT_FALSE(PassesP3LFilters(p.camera, away, FirstThree(p.matches), filters));
  filters.require_visible = false;
  EXPECT_TRUE(PassesP3LFilters(p.camera, away, FirstThree(p.matches), filters));
}

}  // namespace
}  // namespace ulysse
