#pragma once
// Cost functors of M2 (line_pose.cc): the paper's error, i.e. the signed
// distances in ideal pixels of the two projected endpoints of a model edge to
// the support line of its image segment. Two residuals per match.
//
// Two parametrizations, each with an analytic (ceres::SizedCostFunction) and an
// automatic-differentiation (templated functor) version that must agree:
//  - free:   one 7-block [qx qy qz qw tx ty tz] = cam_from_world (Eigen
//            quaternion order), on ceres::ProductManifold<EigenQuaternionManifold,
//            EuclideanManifold<3>> (left-multiplicative rotation update).
//  - planar: one 3-block [theta d1 d2] on top of a fixed initial pose:
//              world_from_cam.R = Rot(up, theta) * world_from_cam_init.R
//              camera centre     = centre_init + d1 * e1 + d2 * e2
//            with (e1, e2, up) orthonormal: the robot turns about the vertical
//            through the camera and slides on the floor; tilt and height stay.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/sized_cost_function.h>

#include "core/estimators/line_match.h"

namespace ulysse::line_pose_internal {

// Points closer than this to the camera plane make a cost evaluation fail, so
// that Ceres rejects the step instead of projecting through the centre.
constexpr double kMinDepth = 1e-6;

// What one match contributes: the model endpoints and the segment's support
// line a*u + b*v + c = 0 (a^2 + b^2 = 1), in ideal pixels.
struct MatchTerm {
  Vector3 P1 = Vector3::Zero(), P2 = Vector3::Zero();
  double a = 0, b = 0, c = 0;
  double fx = 1, fy = 1, cx = 0, cy = 0;
};

// Fills `term` from a match; false when the segment has no direction.
bool MakeMatchTerm(const LineMatch& match, const Camera& camera, MatchTerm* term);

// Signed distance of the projection of x_cam to the support line.
template <typename T>
T SignedDistance(const MatchTerm& m, const Eigen::Matrix<T, 3, 1>& x_cam) {
  const T u = T(m.fx) * x_cam.x() / x_cam.z() + T(m.cx);
  const T v = T(m.fy) * x_cam.y() / x_cam.z() + T(m.cy);
  return T(m.a) * u + T(m.b) * v + T(m.c);
}

// d SignedDistance / d x_cam.
inline Eigen::RowVector3d SignedDistanceGradient(const MatchTerm& m, const Vector3& x_cam) {
  const double iz = 1.0 / x_cam.z();
  const double ax = m.a * m.fx, by = m.b * m.fy;
  return Eigen::RowVector3d(ax * iz, by * iz, -(ax * x_cam.x() + by * x_cam.y()) * iz * iz);
}

// Jacobian (1x6) of a match residual with respect to a world-frame
// perturbation (eps, omega) of world_from_cam (ROS order: position first):
//   centre' = centre + eps,  world_from_cam'.R = Exp(omega) * world_from_cam.R.
// Used for the covariance, whatever the solver's parametrization.
inline Eigen::Matrix<double, 1, 6> WorldPerturbationJacobian(const MatchTerm& m,
                                                            const Matrix3& cam_R_world,
                                                            const Vector3& centre,
                                                            const Vector3& P) {
  const Vector3 v = P - centre;
  const Vector3 x_cam = cam_R_world * v;
  const Eigen::RowVector3d g = SignedDistanceGradient(m, x_cam);
  Matrix3 v_hat;
  v_hat << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  Eigen::Matrix<double, 1, 6> j;
  j.head<3>() = -g * cam_R_world;
  j.tail<3>() = g * cam_R_world * v_hat;
  return j;
}

// ---------------------------------------------------------------- free pose

// Automatic differentiation: ceres::AutoDiffCostFunction<FreePoseResidual, 2, 7>.
struct FreePoseResidual {
  MatchTerm m;
  explicit FreePoseResidual(const MatchTerm& term) : m(term) {}

  template <typename T>
  bool operator()(const T* pose, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose + 4);
    const Vector3* ends[2] = {&m.P1, &m.P2};
    for (int i = 0; i < 2; ++i) {
      const Eigen::Matrix<T, 3, 1> x = q * ends[i]->template cast<T>() + t;
      if (!(x.z() > T(kMinDepth))) return false;
      residuals[i] = SignedDistance(m, x);
    }
    return true;
  }
};

// Analytic derivatives with respect to the 7 ambient coordinates; Ceres maps
// them to the tangent space through the manifold's PlusJacobian. The rotation
// formula v + 2w (q x v) + 2 q x (q x v) is Eigen's; only its values on the
// unit sphere matter, so differentiating it as is gives the right tangent
// derivatives.
class FreePoseCost final : public ceres::SizedCostFunction<2, 7> {
 public:
  explicit FreePoseCost(const MatchTerm& term) : m_(term) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* pose = parameters[0];
    const Eigen::Map<const Eigen::Quaterniond> q(pose);
    const Eigen::Map<const Vector3> t(pose + 4);
    const Vector3 qv = q.vec();
    const double w = q.w();
    const Vector3* ends[2] = {&m_.P1, &m_.P2};
    for (int i = 0; i < 2; ++i) {
      const Vector3& P = *ends[i];
      const Vector3 x = q * P + t;
      if (!(x.z() > kMinDepth)) return false;
      residuals[i] = SignedDistance(m_, x);
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
        Matrix3 p_hat;
        p_hat << 0, -P.z(), P.y(), P.z(), 0, -P.x(), -P.y(), P.x(), 0;
        Eigen::Matrix<double, 3, 7> dx;
        dx.leftCols<3>() = -2.0 * w * p_hat +
                           2.0 * (qv.dot(P) * Matrix3::Identity() + qv * P.transpose() -
                                  2.0 * P * qv.transpose());
        dx.col(3) = 2.0 * qv.cross(P);
        dx.rightCols<3>() = Matrix3::Identity();
        J.row(i) = SignedDistanceGradient(m_, x) * dx;
      }
    }
    return true;
  }

 private:
  MatchTerm m_;
};

// -------------------------------------------------------------- planar pose

// The fixed part of the planar parametrization.
struct PlanarFrame {
  Matrix3 cam_R_world_init = Matrix3::Identity();  // of the initial pose
  Vector3 centre_init = Vector3::Zero();           // camera centre, world frame
  Vector3 up = Vector3::UnitY(), e1 = Vector3::UnitX(), e2 = Vector3::UnitZ();
};

// Builds the frame: `up` normalised, (e1, e2) completing it.
PlanarFrame MakePlanarFrame(const Rigid3& cam_from_world_init, const Vector3& up);
// world_from_cam of the planar parameters [theta d1 d2].
Rigid3 PlanarWorldFromCam(const PlanarFrame& frame, const double* params);

// Automatic differentiation: ceres::AutoDiffCostFunction<PlanarPoseResidual, 2, 3>.
struct PlanarPoseResidual {
  MatchTerm m;
  PlanarFrame f;
  PlanarPoseResidual(const MatchTerm& term, const PlanarFrame& frame) : m(term), f(frame) {}

  template <typename T>
  bool operator()(const T* params, T* residuals) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const T& theta = params[0];
    const V3 centre = f.centre_init.cast<T>() + f.e1.cast<T>() * params[1] +
                      f.e2.cast<T>() * params[2];
    const V3 k = f.up.cast<T>();
    const T c = cos(theta), s = sin(theta);
    const Vector3* ends[2] = {&m.P1, &m.P2};
    for (int i = 0; i < 2; ++i) {
      const V3 v = ends[i]->template cast<T>() - centre;
      // Rot(up, -theta) * v (Rodrigues).
      const V3 r = v * c - k.cross(v) * s + k * (k.dot(v) * (T(1) - c));
      const V3 x = f.cam_R_world_init.cast<T>() * r;
      if (!(x.z() > T(kMinDepth))) return false;
      residuals[i] = SignedDistance(m, x);
    }
    return true;
  }
};

class PlanarPoseCost final : public ceres::SizedCostFunction<2, 3> {
 public:
  PlanarPoseCost(const MatchTerm& term, const PlanarFrame& frame) : m_(term), f_(frame) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* p = parameters[0];
    const double c = std::cos(p[0]), s = std::sin(p[0]);
    const Vector3& k = f_.up;
    const Vector3 centre = f_.centre_init + f_.e1 * p[1] + f_.e2 * p[2];
    const Matrix3 R_neg = c * Matrix3::Identity() - s * Cross(k) + (1 - c) * k * k.transpose();
    const Matrix3 cam_R_world = f_.cam_R_world_init * R_neg;
    const Vector3* ends[2] = {&m_.P1, &m_.P2};
    for (int i = 0; i < 2; ++i) {
      const Vector3 r = R_neg * (*ends[i] - centre);
      const Vector3 x = f_.cam_R_world_init * r;
      if (!(x.z() > kMinDepth)) return false;
      residuals[i] = SignedDistance(m_, x);
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[0]);
        Matrix3 dx;
        dx.col(0) = -f_.cam_R_world_init * k.cross(r);
        dx.col(1) = -cam_R_world * f_.e1;
        dx.col(2) = -cam_R_world * f_.e2;
        J.row(i) = SignedDistanceGradient(m_, x) * dx;
      }
    }
    return true;
  }

 private:
  static Matrix3 Cross(const Vector3& k) {
    Matrix3 m;
    m << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
    return m;
  }
  MatchTerm m_;
  PlanarFrame f_;
};

// ---------------------------------------------------------------- pose prior

// A Gaussian prior on the pose (the odometry's prediction) as residuals
// scaled to pixels: r = pixel_sigma * L^T (x - x_prior), with L L^T the
// prior's information over the free parameters' world-frame perturbation
// (centre displacement, then rotation vector). Its cost is then commensurate
// with the image residuals, whose noise is about pixel_sigma.

// Planar: x = [theta d1 d2] - their prior values; linear, so analytic.
class PlanarPriorCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  // `sqrt_information` (3x3, upper) in the order [theta d1 d2].
  PlanarPriorCost(const Vector3& mean, const Matrix3& sqrt_information)
      : mean_(mean), w_(sqrt_information) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Vector3> p(parameters[0]);
    Eigen::Map<Vector3>{residuals} = w_ * (p - mean_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]} = w_;
    }
    return true;
  }

 private:
  Vector3 mean_;
  Matrix3 w_;
};

// Free: the 7-block [q t] of cam_from_world against a world_from_cam prior;
// x = [centre - centre_prior, rotvec(R_wc R_wc_prior^T)] (ROS order, the
// covariance's convention). Automatic differentiation.
struct FreePriorResidual {
  Vector3 centre_prior;
  Eigen::Quaterniond world_q_cam_prior;
  Matrix6 w;  // sqrt information, residual = w * x
  template <typename T>
  bool operator()(const T* pose, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose);  // cam_from_world
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose + 4);
    const Eigen::Quaternion<T> q_wc = q.conjugate();
    const Eigen::Matrix<T, 3, 1> centre = -(q_wc * t);
    Eigen::Quaternion<T> d = q_wc * world_q_cam_prior.conjugate().template cast<T>();
    if (d.w() < T(0)) d.coeffs() = -d.coeffs();
    // Rotation vector of d; near identity 2 * vec is exact to second order.
    const T s = d.vec().norm();
    Eigen::Matrix<T, 3, 1> omega;
    if (s > T(1e-9)) {
      omega = d.vec() * (T(2) * atan2(s, d.w()) / s);
    } else {
      omega = T(2) * d.vec();
    }
    Eigen::Matrix<T, 6, 1> x;
    x.template head<3>() = centre - centre_prior.cast<T>();
    x.template tail<3>() = omega;
    Eigen::Map<Eigen::Matrix<T, 6, 1>>{residuals} = w.cast<T>() * x;
    return true;
  }
};

}  // namespace ulysse::line_pose_internal
