#include "core/estimators/line_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include <Eigen/Dense>
#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>
#include <ceres/solver.h>

#include "core/estimators/line_pose_cost.h"

namespace ulysse {
namespace line_pose_internal {

bool MakeMatchTerm(const LineMatch& match, const Camera& camera, MatchTerm* term) {
  const Eigen::Vector3d l = Eigen::Vector3d(match.s1.x(), match.s1.y(), 1.0)
                                .cross(Eigen::Vector3d(match.s2.x(), match.s2.y(), 1.0));
  const double n = l.head<2>().norm();
  if (!(n > 1e-9)) return false;
  term->P1 = match.P1;
  term->P2 = match.P2;
  term->a = l.x() / n;
  term->b = l.y() / n;
  term->c = l.z() / n;
  term->fx = camera.fx;
  term->fy = camera.fy;
  term->cx = camera.cx;
  term->cy = camera.cy;
  return true;
}

PlanarFrame MakePlanarFrame(const Rigid3& cam_from_world_init, const Vector3& up) {
  PlanarFrame f;
  f.cam_R_world_init = cam_from_world_init.RotationMatrix();
  f.centre_init = cam_from_world_init.Inverse().translation;
  f.up = up.normalized();
  // e1: the world axis least aligned with up, made orthogonal to it.
  Eigen::Index axis = 0;
  f.up.cwiseAbs().minCoeff(&axis);
  const Vector3 seed = Vector3::Unit(axis);
  f.e1 = (seed - f.up * f.up.dot(seed)).normalized();
  f.e2 = f.up.cross(f.e1);
  return f;
}

Rigid3 PlanarWorldFromCam(const PlanarFrame& f, const double* params) {
  const Matrix3 world_R_cam =
      AxisAngle(f.up, params[0]) * f.cam_R_world_init.transpose();
  return Rigid3(world_R_cam, f.centre_init + f.e1 * params[1] + f.e2 * params[2]);
}

}  // namespace line_pose_internal

namespace {

using namespace line_pose_internal;

bool Finite(const Vector2& v) { return v.allFinite(); }
bool Finite(const Vector3& v) { return v.allFinite(); }

// Why the inputs cannot be used, or empty.
std::string CheckInputs(const std::vector<LineMatch>& matches, const Camera& camera,
                        const Rigid3& initial, const LinePoseOptions& options) {
  std::ostringstream why;
  if (matches.size() < 3) {
    why << "need at least 3 matches, got " << matches.size();
  } else if (auto bad = camera.Validate()) {
    why << "invalid camera: " << *bad;
  } else if (!initial.IsFinite()) {
    why << "initial pose is not finite";
  } else if (options.planar && !(Finite(options.up) && options.up.norm() > 1e-12)) {
    why << "planar motion needs a finite non-zero up axis";
  } else {
    for (size_t i = 0; i < matches.size(); ++i) {
      const LineMatch& m = matches[i];
      if (!Finite(m.P1) || !Finite(m.P2) || !Finite(m.s1) || !Finite(m.s2)) {
        why << "match " << i << " has non-finite coordinates";
        break;
      }
      if ((m.s1 - m.s2).norm() < 1e-9) {
        why << "match " << i << ": segment endpoints coincide";
        break;
      }
      if ((initial * m.P1).z() <= kMinDepth || (initial * m.P2).z() <= kMinDepth) {
        why << "match " << i << ": model edge behind the camera at the initial pose";
        break;
      }
    }
  }
  return why.str();
}

std::unique_ptr<ceres::LossFunction> MakeLoss(const LinePoseOptions& options) {
  const double s = options.loss_scale_px > 0 ? options.loss_scale_px : 1.0;
  switch (options.loss) {
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(s);
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(s);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

// Unrobust per-match residuals and the figure of merit.
void FillResiduals(const std::vector<MatchTerm>& terms, const Rigid3& cam_from_world,
                   LinePoseSummary* summary) {
  summary->residuals_px.resize(terms.size());
  double sum = 0;
  for (size_t i = 0; i < terms.size(); ++i) {
    const double d1 = std::abs(SignedDistance(terms[i], Vector3(cam_from_world * terms[i].P1)));
    const double d2 = std::abs(SignedDistance(terms[i], Vector3(cam_from_world * terms[i].P2)));
    summary->residuals_px[i] = 0.5 * (d1 + d2);
    sum += summary->residuals_px[i];
  }
  summary->mean_error_px = terms.empty() ? 0 : sum / static_cast<double>(terms.size());
}

// The problem linearised at a pose: per match its two residuals, their
// Jacobian with respect to the free parameters, and its robust loss' weight
// (IRLS); G maps the free parameters to the world-frame perturbation
// (eps, omega) of world_from_cam. Planar: 3 free parameters (turn about up,
// two floor directions).
struct Linearization {
  int dof = 6;
  Eigen::Matrix<double, 6, Eigen::Dynamic> G;
  std::vector<Eigen::Matrix<double, 2, Eigen::Dynamic>> J;
  std::vector<Vector2> r;
  std::vector<double> w;
};

Linearization Linearize(const std::vector<MatchTerm>& terms, const Rigid3& cam_from_world,
                        const LinePoseOptions& options, const ceres::LossFunction* loss) {
  Linearization lin;
  lin.dof = options.planar ? 3 : 6;
  const Matrix3 R = cam_from_world.RotationMatrix();
  const Vector3 centre = cam_from_world.Inverse().translation;
  lin.G.resize(6, lin.dof);
  if (options.planar) {
    const PlanarFrame f = MakePlanarFrame(cam_from_world, options.up);
    lin.G.setZero();
    lin.G.block<3, 1>(3, 0) = f.up;
    lin.G.block<3, 1>(0, 1) = f.e1;
    lin.G.block<3, 1>(0, 2) = f.e2;
  } else {
    lin.G = Matrix6::Identity();
  }
  for (const MatchTerm& t : terms) {
    Eigen::Matrix<double, 2, 6> J6;
    J6.row(0) = WorldPerturbationJacobian(t, R, centre, t.P1);
    J6.row(1) = WorldPerturbationJacobian(t, R, centre, t.P2);
    const Vector2 r(SignedDistance(t, Vector3(cam_from_world * t.P1)),
                    SignedDistance(t, Vector3(cam_from_world * t.P2)));
    double w = 1;
    if (loss != nullptr) {
      double rho[3];
      loss->Evaluate(r.squaredNorm(), rho);
      w = rho[1];
    }
    lin.J.push_back(J6 * lin.G);
    lin.r.push_back(r);
    lin.w.push_back(w);
  }
  return lin;
}

// Gauss-Newton covariance sigma^2 (J^T W J)^-1 in the world-frame perturbation
// of world_from_cam; W holds the robust loss' first-order weights (IRLS).
// Planar: the covariance of the 3 free parameters, mapped into 6x6 (rank 3).
void FillCovariance(const std::vector<MatchTerm>& terms, const Rigid3& cam_from_world,
                    const LinePoseOptions& options, const ceres::LossFunction* loss,
                    LinePoseSummary* summary) {
  const int dof = options.planar ? 3 : 6;
  const int m = 2 * static_cast<int>(terms.size());
  if (m <= dof) return;
  const Linearization lin = Linearize(terms, cam_from_world, options, loss);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dof, dof);
  double weighted_sq = 0;
  for (size_t i = 0; i < terms.size(); ++i) {
    H += lin.w[i] * lin.J[i].transpose() * lin.J[i];
    weighted_sq += lin.w[i] * lin.r[i].squaredNorm();
  }
  const Eigen::MatrixXd& G = lin.G;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  const Eigen::VectorXd ev = eig.eigenvalues();
  if (!(ev.minCoeff() > 1e-12 * std::max(1.0, ev.maxCoeff()))) return;  // rank deficient
  const double sigma2 = weighted_sq / (m - dof);
  const Eigen::MatrixXd cov =
      sigma2 * eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::MatrixXd unit = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  summary->covariance = G * cov * G.transpose();
  summary->covariance_unit_px = G * unit * G.transpose();
  summary->covariance_valid = summary->covariance.allFinite() && summary->covariance_unit_px.allFinite();
  if (!summary->covariance_valid) {
    summary->covariance.setZero();
    summary->covariance_unit_px.setZero();
  }
}

// Upper-triangular W with W^T W = inverse(cov); false when cov is not
// positive definite.
template <int N>
bool SqrtInformation(const Eigen::Matrix<double, N, N>& cov, Eigen::Matrix<double, N, N>* w) {
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(cov.inverse());
  if (llt.info() != Eigen::Success || !cov.allFinite()) return false;
  *w = llt.matrixU();
  return w->allFinite();
}

// The prior's residual block; a prior that is not positive definite is left out.
void AddPrior(const PosePrior& prior, bool planar, const PlanarFrame& frame, ceres::Problem* problem,
              double* planar_params, double* pose) {
  if (!prior.world_from_cam.IsFinite() || !(prior.pixel_sigma > 0)) return;
  if (planar) {
    // Parameters [theta d1 d2] <-> perturbation columns (up; e1; e2).
    Eigen::Matrix<double, 6, 3> G = Eigen::Matrix<double, 6, 3>::Zero();
    G.block<3, 1>(3, 0) = frame.up;
    G.block<3, 1>(0, 1) = frame.e1;
    G.block<3, 1>(0, 2) = frame.e2;
    const Matrix3 cov = G.transpose() * prior.covariance * G;
    Matrix3 w;
    if (!SqrtInformation<3>(cov, &w)) return;
    const Matrix3 dR = prior.world_from_cam.RotationMatrix() * frame.cam_R_world_init;
    const Vector3 d = prior.world_from_cam.translation - frame.centre_init;
    const Vector3 mean(RotationVector(dR).dot(frame.up), d.dot(frame.e1), d.dot(frame.e2));
    problem->AddResidualBlock(new PlanarPriorCost(mean, prior.pixel_sigma * w), nullptr, planar_params);
  } else {
    Matrix6 w;
    if (!SqrtInformation<6>(prior.covariance, &w)) return;
    auto* residual = new FreePriorResidual{prior.world_from_cam.translation, prior.world_from_cam.rotation,
                                           prior.pixel_sigma * w};
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<FreePriorResidual, 6, 7>(residual), nullptr,
                              pose);
  }
}

}  // namespace

LinePoseSummary EstimateLinePose(const std::vector<LineMatch>& matches, const Camera& camera,
                                 const Rigid3& initial_cam_from_world,
                                 const LinePoseOptions& options) {
  LinePoseSummary summary;
  summary.cam_from_world = initial_cam_from_world;
  if (std::string why = CheckInputs(matches, camera, initial_cam_from_world, options);
      !why.empty()) {
    summary.message = why;
    return summary;
  }
  std::vector<MatchTerm> terms(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) MakeMatchTerm(matches[i], camera, &terms[i]);

  // The problem does not own the loss: it is needed again for the covariance.
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);

  const Rigid3 init = initial_cam_from_world;
  double pose[7];  // free: [qx qy qz qw tx ty tz] of cam_from_world
  double planar[3] = {0, 0, 0};
  PlanarFrame frame;
  if (options.planar) {
    frame = MakePlanarFrame(init, options.up);
    for (const MatchTerm& t : terms) {
      ceres::CostFunction* cost =
          options.analytic_derivatives
              ? static_cast<ceres::CostFunction*>(new PlanarPoseCost(t, frame))
              : new ceres::AutoDiffCostFunction<PlanarPoseResidual, 2, 3>(
                    new PlanarPoseResidual(t, frame));
      problem.AddResidualBlock(cost, loss.get(), planar);
    }
  } else {
    Eigen::Map<Eigen::Quaterniond>{pose} = init.rotation.normalized();
    Eigen::Map<Vector3>{pose + 4} = init.translation;
    for (const MatchTerm& t : terms) {
      ceres::CostFunction* cost =
          options.analytic_derivatives
              ? static_cast<ceres::CostFunction*>(new FreePoseCost(t))
              : new ceres::AutoDiffCostFunction<FreePoseResidual, 2, 7>(new FreePoseResidual(t));
      problem.AddResidualBlock(cost, loss.get(), pose);
    }
    problem.SetManifold(pose, new ceres::ProductManifold<ceres::EigenQuaternionManifold,
                                                         ceres::EuclideanManifold<3>>());
  }
  if (options.prior) AddPrior(*options.prior, options.planar, frame, &problem, planar, pose);

  auto current_pose = [&]() {
    return options.planar ? PlanarWorldFromCam(frame, planar).Inverse()
                          : Rigid3(Eigen::Quaterniond(pose), Vector3(pose + 4));
  };

  if (options.max_iterations <= 0) {
    double cost = 0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
    summary.initial_cost = summary.final_cost = cost;
    summary.message = "max_iterations <= 0: evaluated at the initial pose only";
  } else {
    ceres::Solver::Options solver_options;
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.function_tolerance = options.function_tolerance;
    solver_options.parameter_tolerance = options.parameter_tolerance;
    // Fixed-iteration mode (both tolerances 0) must not stop on the gradient either.
    solver_options.gradient_tolerance =
        (options.function_tolerance == 0 && options.parameter_tolerance == 0) ? 0 : 1e-10;
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.logging_type = ceres::SILENT;
    solver_options.minimizer_progress_to_stdout = false;
    solver_options.num_threads = 1;
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver_options, &problem, &ceres_summary);
    summary.initial_cost = ceres_summary.initial_cost;
    summary.final_cost = ceres_summary.final_cost;
    // Ceres lists iteration 0 (the initial evaluation) too.
    summary.iterations = std::max<int>(0, static_cast<int>(ceres_summary.iterations.size()) - 1);
    summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
    summary.message = ceres_summary.message;
    if (ceres_summary.termination_type == ceres::FAILURE) summary.converged = false;
  }

  const Rigid3 result = current_pose();
  if (!result.IsFinite()) {
    summary.converged = false;
    summary.message += " (non-finite pose, kept the initial one)";
    FillResiduals(terms, init, &summary);
    return summary;
  }
  summary.cam_from_world = result;
  FillResiduals(terms, result, &summary);
  if (options.compute_covariance) FillCovariance(terms, result, options, loss.get(), &summary);
  return summary;
}

std::vector<Vector6> LeaveOneOutShifts(const std::vector<LineMatch>& matches, const Camera& camera,
                                      const Rigid3& cam_from_world, const LinePoseOptions& options) {
  const size_t n = matches.size();
  std::vector<Vector6> shifts(n, Vector6::Constant(std::numeric_limits<double>::quiet_NaN()));
  const int dof = options.planar ? 3 : 6;
  if (2 * static_cast<int>(n) <= dof + 2 || !cam_from_world.IsFinite()) return shifts;
  std::vector<MatchTerm> terms(n);
  for (size_t i = 0; i < n; ++i) {
    if (!MakeMatchTerm(matches[i], camera, &terms[i])) return shifts;
  }
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options);
  const Linearization lin = Linearize(terms, cam_from_world, options, loss.get());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dof, dof);
  for (size_t i = 0; i < n; ++i) H += lin.w[i] * lin.J[i].transpose() * lin.J[i];
  for (size_t i = 0; i < n; ++i) {
    const Eigen::MatrixXd Hi = H - lin.w[i] * lin.J[i].transpose() * lin.J[i];
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(Hi);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) continue;
    // Without match i the gradient at the fit is -w J_i^T r_i: one step.
    const Eigen::VectorXd delta = ldlt.solve(lin.w[i] * lin.J[i].transpose() * lin.r[i]);
    if (delta.allFinite()) shifts[i] = lin.G * delta;
  }
  return shifts;
}

}  // namespace ulysse
