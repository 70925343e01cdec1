// M2 (Lowe's iterative pose from N lines): derivatives, accuracy under noise,
// robustness, planar motion, fixed iterations, covariance, bad inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <ceres/autodiff_cost_function.h>

#include "core/estimators/line_pose.h"
#include "core/estimators/line_pose_cost.h"
#include "core/estimators/p3l.h"
#include "core/estimators/synthetic_lines.h"

namespace ulysse {
namespace {

using namespace line_pose_internal;

// cam_from_world moved by a rotation of `deg` about a random axis and a
// translation of `metres` in a random direction (camera frame).
Rigid3 Perturb(const Rigid3& cam_from_world, double deg, double metres, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  const Vector3 axis = Vector3(g(rng), g(rng), g(rng)).normalized();
  const Vector3 dir = Vector3(g(rng), g(rng), g(rng)).normalized();
  return Rigid3(AxisAngle(axis, Deg2Rad(deg)), dir * metres) * cam_from_world;
}

double RotErrDeg(const Rigid3& a, const Rigid3& b) { return RotationDistanceDeg(a, b); }
double CentreErr(const Rigid3& cam_from_world_a, const Rigid3& cam_from_world_b) {
  return PositionDistance(cam_from_world_a.Inverse(), cam_from_world_b.Inverse());
}

SyntheticLineProblem MakeProblem(std::mt19937& rng, int n, double noise,
                                 double outliers = 0.0) {
  SyntheticLineOptions o;
  o.num_lines = n;
  o.pixel_noise = noise;
  o.outlier_fraction = outliers;
  return MakeSyntheticLineProblem(rng, o);
}

// ------------------------------------------------------------ derivatives

TEST(LinePoseCost, AnalyticJacobiansMatchAutodiff) {
  std::mt19937 rng(11);
  double worst_free = 0, worst_planar = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const SyntheticLineProblem p = MakeProblem(rng, 5, 1.0);
    const Rigid3 at = Perturb(p.cam_from_world, 2.0, 0.1, rng);
    for (const LineMatch& match : p.matches) {
      MatchTerm term;
      ASSERT_TRUE(MakeMatchTerm(match, p.camera, &term));
      {  // free
        double pose[7];
        Eigen::Map<Eigen::Quaterniond>{pose} = at.rotation;
        Eigen::Map<Vector3>{pose + 4} = at.translation;
        const double* params[1] = {pose};
        double r_a[2] = {}, r_d[2] = {}, j_a[14] = {}, j_d[14] = {};
        double* jac_a[1] = {j_a};
        double* jac_d[1] = {j_d};
        FreePoseCost analytic(term);
        ceres::AutoDiffCostFunction<FreePoseResidual, 2, 7> autodiff(new FreePoseResidual(term));
        ASSERT_TRUE(analytic.Evaluate(params, r_a, jac_a));
        ASSERT_TRUE(autodiff.Evaluate(params, r_d, jac_d));
        for (int i = 0; i < 2; ++i) EXPECT_NEAR(r_a[i], r_d[i], 1e-9);
        for (int i = 0; i < 14; ++i) {
          const double err = std::abs(j_a[i] - j_d[i]) / std::max(1.0, std::abs(j_d[i]));
          worst_free = std::max(worst_free, err);
        }
      }
      {  // planar, at a non-zero parameter vector
        const PlanarFrame frame = MakePlanarFrame(at, Vector3(0.3, -1, 0.2));
        double x[3] = {0.05, 0.1, -0.07};
        const double* params[1] = {x};
        double r_a[2] = {}, r_d[2] = {}, j_a[6] = {}, j_d[6] = {};
        double* jac_a[1] = {j_a};
        double* jac_d[1] = {j_d};
        PlanarPoseCost analytic(term, frame);
        ceres::AutoDiffCostFunction<PlanarPoseResidual, 2, 3> autodiff(
            new PlanarPoseResidual(term, frame));
        const bool ok_a = analytic.Evaluate(params, r_a, jac_a);
        const bool ok_d = autodiff.Evaluate(params, r_d, jac_d);
        ASSERT_EQ(ok_a, ok_d);
        if (!ok_a) continue;
        for (int i = 0; i < 2; ++i) EXPECT_NEAR(r_a[i], r_d[i], 1e-9);
        for (int i = 0; i < 6; ++i) {
          const double err = std::abs(j_a[i] - j_d[i]) / std::max(1.0, std::abs(j_d[i]));
          worst_planar = std::max(worst_planar, err);
        }
      }
    }
  }
  EXPECT_LT(worst_free, 1e-6);
  EXPECT_LT(worst_planar, 1e-6);
}

TEST(LinePoseCost, ResidualIsThePapersError) {
  std::mt19937 rng(12);
  const SyntheticLineProblem p = MakeProblem(rng, 10, 1.0);
  const Rigid3 at = Perturb(p.cam_from_world, 1.0, 0.05, rng);
  LinePoseOptions o;
  o.max_iterations = 0;
  const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, at, o);
  ASSERT_EQ(s.residuals_px.size(), p.matches.size());
  double sum = 0;
  for (size_t i = 0; i < p.matches.size(); ++i) {
    const Vector2 d = EndpointLineDistances(p.camera, at, p.matches[i]);
    EXPECT_NEAR(s.residuals_px[i], 0.5 * (d[0] + d[1]), 1e-9);
    sum += 0.5 * (d[0] + d[1]);
  }
  EXPECT_NEAR(s.mean_error_px, sum / p.matches.size(), 1e-9);
  EXPECT_EQ(s.iterations, 0);
}

TEST(LinePose, AnalyticAndAutodiffGiveTheSameSolution) {
  std::mt19937 rng(13);
  for (bool planar : {false, true}) {
    for (int trial = 0; trial < 10; ++trial) {
      const SyntheticLineProblem p = MakeProblem(rng, 15, 1.0);
      const Rigid3 start = Perturb(p.cam_from_world, 3.0, 0.2, rng);
      LinePoseOptions o;
      o.planar = planar;
      o.analytic_derivatives = true;
      const LinePoseSummary a = EstimateLinePose(p.matches, p.camera, start, o);
      o.analytic_derivatives = false;
      const LinePoseSummary d = EstimateLinePose(p.matches, p.camera, start, o);
      ASSERT_TRUE(a.converged) << a.message;
      ASSERT_TRUE(d.converged) << d.message;
      EXPECT_LT(RotErrDeg(a.cam_from_world, d.cam_from_world), 1e-6);
      EXPECT_LT((a.cam_from_world.translation - d.cam_from_world.translation).norm(), 1e-6);
      EXPECT_NEAR(a.final_cost, d.final_cost, 1e-9 * std::max(1.0, a.final_cost));
    }
  }
}

// ----------------------------------------------------------------- accuracy

TEST(LinePose, ExactWithoutNoise) {
  std::mt19937 rng(21);
  for (int n : {3, 4, 10, 50}) {
    for (int trial = 0; trial < 10; ++trial) {
      const SyntheticLineProblem p = MakeProblem(rng, n, 0.0);
      const Rigid3 start = Perturb(p.cam_from_world, 2.0, 0.1, rng);
      const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, start);
      EXPECT_LT(s.mean_error_px, 1e-6) << "n=" << n << " " << s.message;
      if (n >= 4) {  // 3 lines may have several exact poses near each other
        EXPECT_LT(RotErrDeg(s.cam_from_world, p.cam_from_world), 1e-5) << "n=" << n;
        EXPECT_LT(CentreErr(s.cam_from_world, p.cam_from_world), 1e-6) << "n=" << n;
      }
    }
  }
}

// Noise sweep, N = 20, 40 trials per level from a perturbed start (3 deg,
// 0.2 m). The bounds are about 3x the means measured when writing the test
// (rotation about 0.14 deg and camera centre about 1.2 cm per pixel of noise,
// for a scene 2-8 m deep seen by a 500 px camera).
TEST(LinePose, NoiseSweepErrorBoundedPerLevel) {
  std::mt19937 rng(22);
  for (double noise : {0.0, 0.5, 1.0, 1.5, 2.0}) {
    double rot = 0, centre = 0, merit = 0;
    int converged = 0;
    const int trials = 40;
    for (int t = 0; t < trials; ++t) {
      const SyntheticLineProblem p = MakeProblem(rng, 20, noise);
      const Rigid3 start = Perturb(p.cam_from_world, 3.0, 0.2, rng);
      const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, start);
      converged += s.converged;
      rot += RotErrDeg(s.cam_from_world, p.cam_from_world) / trials;
      centre += CentreErr(s.cam_from_world, p.cam_from_world) / trials;
      merit += s.mean_error_px / trials;
    }
    std::printf("noise %.2f px: mean rotation %.4f deg, centre %.4f m, merit %.3f px\n", noise, rot,
                centre, merit);
    EXPECT_EQ(converged, trials) << "noise " << noise;
    EXPECT_LE(rot, 1e-6 + 0.4 * noise) << "noise " << noise;
    EXPECT_LE(centre, 1e-6 + 0.035 * noise) << "noise " << noise;
    // The figure of merit follows the noise (measured: about 0.92 sigma, the
    // segments being sub-pieces whose line errors grow towards the edge ends).
    EXPECT_LE(merit, 1e-6 + 1.2 * noise) << "noise " << noise;
    EXPECT_GE(merit, 0.6 * noise) << "noise " << noise;
  }
}

TEST(LinePose, ConvergesFromTheP3LSolution) {
  std::mt19937 rng(23);
  int tried = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const SyntheticLineProblem p = MakeProblem(rng, 20, 1.0);
    const std::array<LineMatch, 3> three = {p.matches[0], p.matches[1], p.matches[2]};
    std::vector<Rigid3> solutions;
    if (SolveP3L(MakeP3LProblem(p.camera, three), &solutions) <= 0) continue;
    // The M1 solution nearest the truth with every edge in front (the
    // initial-pose test covers choosing it without the truth).
    const Rigid3* best = nullptr;
    for (const Rigid3& s : solutions) {
      bool in_front = true;
      for (const LineMatch& m : p.matches) in_front &= (s * m.P1).z() > 0 && (s * m.P2).z() > 0;
      if (in_front && (best == nullptr || RotErrDeg(s, p.cam_from_world) <
                                              RotErrDeg(*best, p.cam_from_world))) {
        best = &s;
      }
    }
    if (best == nullptr || RotErrDeg(*best, p.cam_from_world) > 20) continue;  // M1 on 3 noisy lines can be far off
    ++tried;
    const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, *best);
    ASSERT_TRUE(s.converged) << s.message;
    EXPECT_LT(RotErrDeg(s.cam_from_world, p.cam_from_world), 0.3);
    EXPECT_LT(CentreErr(s.cam_from_world, p.cam_from_world), 0.1);
    EXPECT_LT(s.mean_error_px, 1.2);
  }
  EXPECT_GE(tried, 20);
}

// ------------------------------------------------------------- robustness

TEST(LinePose, RobustLossToleratesThirtyPercentWrongMatches) {
  std::mt19937 rng(31);
  for (RobustLoss loss : {RobustLoss::kCauchy, RobustLoss::kHuber}) {
    int good = 0, good_plain = 0;
    const int trials = 20;
    for (int t = 0; t < trials; ++t) {
      const SyntheticLineProblem p = MakeProblem(rng, 30, 0.5, 0.3);
      const Rigid3 start = Perturb(p.cam_from_world, 2.0, 0.1, rng);
      LinePoseOptions o;
      o.loss = loss;
      o.loss_scale_px = 1.0;
      const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, start, o);
      const LinePoseSummary plain = EstimateLinePose(p.matches, p.camera, start);
      const bool ok = RotErrDeg(s.cam_from_world, p.cam_from_world) < 0.2 &&
                      CentreErr(s.cam_from_world, p.cam_from_world) < 0.05;
      good += ok;
      good_plain += RotErrDeg(plain.cam_from_world, p.cam_from_world) < 0.2 &&
                    CentreErr(plain.cam_from_world, p.cam_from_world) < 0.05;
      // The inliers' errors stay at the noise level.
      double inlier_err = 0;
      int inliers = 0;
      for (size_t i = 0; i < p.matches.size(); ++i) {
        if (!p.inlier[i]) continue;
        inlier_err += s.residuals_px[i];
        ++inliers;
      }
      if (loss == RobustLoss::kCauchy) {
        EXPECT_TRUE(s.converged) << s.message;
        EXPECT_LT(inlier_err / inliers, 1.0);
      }
    }
    if (loss == RobustLoss::kCauchy) {
      EXPECT_EQ(good, trials);
    } else {
      EXPECT_GE(good, trials * 3 / 4);  // Huber's linear tails still pull a little
    }
    EXPECT_LT(good_plain, good);  // the loss is what makes it work
  }
}

// ---------------------------------------------------------------- planar

TEST(LinePose, PlanarRecoversPlanarMotionAndKeepsTiltAndHeight) {
  std::mt19937 rng(41);
  const Vector3 up = Vector3::UnitY();
  for (int t = 0; t < 20; ++t) {
    const SyntheticLineProblem p = MakeProblem(rng, 15, 0.5);
    // Start: the truth moved by a planar motion (turn about up through the
    // camera, slide orthogonal to up).
    const Rigid3 world_from_cam = p.cam_from_world.Inverse();
    std::uniform_real_distribution<double> u(-1, 1);
    const Matrix3 turn = AxisAngle(up, Deg2Rad(4 * u(rng)));
    const Vector3 slide(0.3 * u(rng), 0, 0.3 * u(rng));
    const Rigid3 start_wc(turn * world_from_cam.RotationMatrix(), world_from_cam.translation + slide);
    const Rigid3 start = start_wc.Inverse();
    LinePoseOptions o;
    o.planar = true;
    o.up = up;
    const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, start, o);
    ASSERT_TRUE(s.converged) << s.message;
    EXPECT_LT(RotErrDeg(s.cam_from_world, p.cam_from_world), 0.25);  // measured max 0.10
    EXPECT_LT(CentreErr(s.cam_from_world, p.cam_from_world), 0.03);
    // Height and the direction of `up` in the camera frame are the start's.
    const Rigid3 est_wc = s.cam_from_world.Inverse();
    EXPECT_NEAR(est_wc.translation.dot(up), start_wc.translation.dot(up), 1e-9);
    EXPECT_LT((s.cam_from_world.rotation * up - start.rotation * up).norm(), 1e-9);
    // Its covariance has rank 3: nothing along up, no tilt.
    ASSERT_TRUE(s.covariance_valid);
    EXPECT_LT(std::abs(s.covariance(1, 1)), 1e-15);  // y = up
    EXPECT_LT(std::abs(s.covariance(3, 3)), 1e-15);  // rotation about x
    EXPECT_LT(std::abs(s.covariance(5, 5)), 1e-15);  // rotation about z
    EXPECT_GT(s.covariance(4, 4), 0);
  }
}

// ------------------------------------------------------- leave one out

// The linearised pose without each match (one Gauss-Newton step from the fit
// of all) agrees with the pose fitted again without it, free and planar, with
// one match paired with a wrong segment: both name the same match as the one
// that moves the pose most (what the tracker refits without).
TEST(LinePose, LeaveOneOutShiftsAgreeWithRefitsAndFindTheWrongMatch) {
  std::mt19937 rng(53);
  for (const bool planar : {false, true}) {
    SCOPED_TRACE(planar ? "planar" : "free");
    for (int t = 0; t < 10; ++t) {
      SyntheticLineProblem p = MakeProblem(rng, 12, 0.3);
      // One wrong match: its segment moved 6 px sideways.
      LineMatch& wrong = p.matches[t % p.matches.size()];
      const Vector2 d = (wrong.s2 - wrong.s1).normalized();
      wrong.s1 += 6 * Vector2(-d.y(), d.x());
      wrong.s2 += 6 * Vector2(-d.y(), d.x());
      LinePoseOptions o;
      o.planar = planar;
      const LinePoseSummary all = EstimateLinePose(p.matches, p.camera, p.cam_from_world, o);
      ASSERT_TRUE(all.converged) << all.message;
      const std::vector<Vector6> shifts = LeaveOneOutShifts(p.matches, p.camera, all.cam_from_world, o);
      ASSERT_EQ(shifts.size(), p.matches.size());
      size_t strongest_linear = 0, strongest_exact = 0;
      double most_linear = -1, most_exact = -1;
      for (size_t i = 0; i < p.matches.size(); ++i) {
        ASSERT_TRUE(shifts[i].allFinite());
        std::vector<LineMatch> rest = p.matches;
        rest.erase(rest.begin() + static_cast<long>(i));
        const LinePoseSummary without = EstimateLinePose(rest, p.camera, all.cam_from_world, o);
        ASSERT_TRUE(without.converged) << without.message;
        const Rigid3 a = all.cam_from_world.Inverse(), b = without.cam_from_world.Inverse();
        const double exact_m = PositionDistance(a, b), exact_deg = RotationDistanceDeg(a, b);
        const double linear_m = shifts[i].head<3>().norm(), linear_deg = Rad2Deg(shifts[i].tail<3>().norm());
        EXPECT_NEAR(linear_m, exact_m, 0.1 * exact_m + 1e-4) << "match " << i;
        EXPECT_NEAR(linear_deg, exact_deg, 0.1 * exact_deg + 1e-3) << "match " << i;
        // In units of the tracker's bound (2.5 cm, 0.5 deg).
        const double pull_linear = linear_m / 0.025 + linear_deg / 0.5, pull_exact = exact_m / 0.025 + exact_deg / 0.5;
        if (pull_linear > most_linear) {
          most_linear = pull_linear;
          strongest_linear = i;
        }
        if (pull_exact > most_exact) {
          most_exact = pull_exact;
          strongest_exact = i;
        }
      }
      EXPECT_EQ(strongest_linear, strongest_exact);
    }
  }
}

// ------------------------------------------------------- fixed iterations

TEST(LinePose, FixedNumberOfIterationsFromAGivenPose) {
  std::mt19937 rng(51);
  const SyntheticLineProblem p = MakeProblem(rng, 20, 1.0);
  const Rigid3 start = Perturb(p.cam_from_world, 10.0, 0.5, rng);
  LinePoseOptions o;
  o.max_iterations = 5;
  o.function_tolerance = 0;
  o.parameter_tolerance = 0;
  Rigid3 pose = start;
  double last_cost = std::numeric_limits<double>::infinity();
  int total = 0;
  for (int batch = 0; batch < 4; ++batch) {
    const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, pose, o);
    EXPECT_LE(s.iterations, 5);
    EXPECT_GE(s.iterations, 1);
    EXPECT_LE(s.final_cost, s.initial_cost);
    EXPECT_LE(s.final_cost, last_cost);
    if (batch == 0) {
      EXPECT_EQ(s.iterations, 5);  // far from the solution: all five ran
      EXPECT_FALSE(s.converged);
    }
    last_cost = s.final_cost;
    total += s.iterations;
    pose = s.cam_from_world;
  }
  EXPECT_GE(total, 10);
  const LinePoseSummary full = EstimateLinePose(p.matches, p.camera, start);
  ASSERT_TRUE(full.converged);
  EXPECT_LT(RotErrDeg(pose, full.cam_from_world), 1e-3);
  EXPECT_NEAR(last_cost, full.final_cost, 1e-6 * full.final_cost);
}

// ------------------------------------------------------------- covariance

// The predicted covariance against the spread of estimates over noisy trials
// (fixed truth and edges, segments = noisy full projections so that the
// residual errors are independent, as the formula assumes).
TEST(LinePose, CovarianceMatchesEmpiricalSpread) {
  std::mt19937 rng(61);
  SyntheticLineOptions so;
  so.num_lines = 12;
  so.min_segment_fraction = so.max_segment_fraction = 1.0;
  const SyntheticLineProblem base = MakeSyntheticLineProblem(rng, so);
  const Rigid3 truth_wc = base.cam_from_world.Inverse();
  const double sigma = 1.0;
  std::normal_distribution<double> g(0, sigma);
  const int trials = 400;
  Matrix6 empirical = Matrix6::Zero(), predicted = Matrix6::Zero();
  for (int t = 0; t < trials; ++t) {
    std::vector<LineMatch> m = base.noise_free;
    for (LineMatch& x : m) {
      x.s1 += Vector2(g(rng), g(rng));
      x.s2 += Vector2(g(rng), g(rng));
    }
    const LinePoseSummary s = EstimateLinePose(m, base.camera, base.cam_from_world);
    ASSERT_TRUE(s.converged) << s.message;
    ASSERT_TRUE(s.covariance_valid);
    const Rigid3 wc = s.cam_from_world.Inverse();
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = wc.translation - truth_wc.translation;
    e.tail<3>() = RotationVector(wc.RotationMatrix() * truth_wc.RotationMatrix().transpose());
    empirical += e * e.transpose() / trials;
    predicted += s.covariance / trials;
  }
  for (int i = 0; i < 6; ++i) {
    const double ratio = empirical(i, i) / predicted(i, i);
    EXPECT_GT(ratio, 0.7) << "axis " << i;
    EXPECT_LT(ratio, 1.3) << "axis " << i;
  }
  // Whole matrix: the whitened empirical covariance is near the identity.
  const Eigen::LLT<Matrix6> llt(predicted);
  const Matrix6 Linv = Matrix6(llt.matrixL()).inverse();
  const Matrix6 whitened = Linv * empirical * Linv.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(whitened);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.6);
  EXPECT_LT(eig.eigenvalues().maxCoeff(), 1.4);
}

// ------------------------------------------------------------ bad inputs

TEST(LinePose, BadInputsReturnAMessageNeverThrow) {
  std::mt19937 rng(71);
  const SyntheticLineProblem p = MakeProblem(rng, 6, 0.5);
  auto fails = [&](const std::vector<LineMatch>& m, const Rigid3& pose, const char* what) {
    LinePoseSummary s;
    EXPECT_NO_THROW(s = EstimateLinePose(m, p.camera, pose)) << what;
    EXPECT_FALSE(s.converged) << what;
    EXPECT_FALSE(s.message.empty()) << what;
    EXPECT_EQ(s.iterations, 0) << what;
  };
  fails({}, p.cam_from_world, "no matches");
  fails({p.matches[0], p.matches[1]}, p.cam_from_world, "two matches");
  std::vector<LineMatch> m = p.matches;
  m[2].s1.x() = std::numeric_limits<double>::quiet_NaN();
  fails(m, p.cam_from_world, "NaN segment");
  m = p.matches;
  m[3].P2.z() = std::numeric_limits<double>::infinity();
  fails(m, p.cam_from_world, "infinite model point");
  m = p.matches;
  m[1].s2 = m[1].s1;
  fails(m, p.cam_from_world, "zero-length segment");
  // Behind the camera: turn the camera around.
  fails(p.matches, Rigid3(AxisAngle(Vector3::UnitY(), M_PI), Vector3::Zero()) * p.cam_from_world,
        "behind the camera");
  Rigid3 nan_pose = p.cam_from_world;
  nan_pose.translation.x() = std::numeric_limits<double>::quiet_NaN();
  fails(p.matches, nan_pose, "NaN pose");
  Camera bad = p.camera;
  bad.fx = -1;
  LinePoseSummary s;
  EXPECT_NO_THROW(s = EstimateLinePose(p.matches, bad, p.cam_from_world));
  EXPECT_FALSE(s.converged);
  EXPECT_FALSE(s.message.empty());
}

}  // namespace
}  // namespace ulysse
