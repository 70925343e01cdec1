#include "core/estimators/p3l.h"

#include <algorithm>
#include <cmath>

#include "core/estimators/p3l_parallel.h"
#include "core/estimators/p3l_polynomial.h"

namespace ulysse {

P3LProblem MakeP3LProblem(const Camera& camera, const std::array<LineMatch, 3>& matches) {
  P3LProblem problem;
  for (int i = 0; i < 3; ++i) {
    problem.points[i] = matches[i].P1;
    // Zero for a zero-length edge or segment; SolveP3L reports it as degenerate.
    problem.directions[i] = (matches[i].P2 - matches[i].P1).normalized();
    problem.plane_normals[i] = InterpretationPlaneNormal(camera, matches[i].s1, matches[i].s2);
  }
  return problem;
}

// Derivation. Rotation constraints: n_i . R v_i = 0, i = 0..2 (the rotated
// model direction lies in the interpretation plane). Change frames so that the
// first constraint holds by construction: Rc (camera) maps n_0 to e_z and Rw
// (world) maps v_0 to e_x, R = Rc^T R' Rw. R' e_x must lie in the plane z = 0,
// so R' = Rz(theta) Rx(phi): every such rotation has this form. With
// c, s = cos, sin theta and C, S = cos, sin phi, and n, v the transformed
// vectors of lines 1 and 2, each remaining constraint reads
//   a_i C + b_i S + d_i = 0,   a_i = v_y (c n_y - s n_x) + n_z v_z,
//                              b_i = -v_z (c n_y - s n_x) + n_z v_y,
//                              d_i = v_x (c n_x + s n_y),
// linear in (C, S) with coefficients affine in (c, s). Cramer's rule gives
// C = (b_1 d_2 - b_2 d_1) / D, S = (a_2 d_1 - a_1 d_2) / D, D = a_1 b_2 - a_2 b_1,
// and C^2 + S^2 = 1 gives the eliminant (b_1 d_2 - b_2 d_1)^2 + (a_2 d_1 -
// a_1 d_2)^2 - D^2 = 0, of degree 4 in (c, s). With u = tan(theta / 2),
// c = (1 - u^2) / (1 + u^2), s = 2u / (1 + u^2), times (1 + u^2)^4, it is the
// degree-8 polynomial of Dhome et al. Its roots with |u| <= 1 are found
// directly, those with |u| >= 1 as the roots w = 1/u of the reversed
// polynomial, so both searches run on [-1, 1] and theta = pi (u = inf) is no
// special case. Each root gives one (C, S), hence one rotation, which is
// polished by Gauss-Newton on the three constraints; the translation then
// solves the 3x3 linear system n_i . (R p_i + t) = 0.
namespace {

// Coefficients (alpha, beta, gamma) of alpha c + beta s + gamma.
using Linear = Eigen::Vector3d;
// Polynomials in u, increasing powers.
using Quadratic = Eigen::Matrix<double, 3, 1>;
using Quartic = Eigen::Matrix<double, 5, 1>;
using Octic = Eigen::Matrix<double, 9, 1>;

// (1 + u^2) (alpha c + beta s + gamma) with the half-angle substitution.
Quadratic Homogenize(const Linear& l) {
  return Quadratic(l[0] + l[2], 2 * l[1], l[2] - l[0]);
}

Quartic Mul(const Quadratic& p, const Quadratic& q) {
  Quartic r = Quartic::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[i + j] += p[i] * q[j];
  }
  return r;
}

Octic Square(const Quartic& p) {
  Octic r = Octic::Zero();
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) r[i + j] += p[i] * p[j];
  }
  return r;
}

// Rows: a unit vector orthogonal to `z`, another, and `z`: maps z to e_z.
Matrix3 FrameWithThirdAxis(const Vector3& z) {
  const Vector3 helper = std::abs(z.x()) < 0.6 ? Vector3::UnitX() : Vector3::UnitY();
  const Vector3 x = helper.cross(z).normalized();
  Matrix3 m;
  m.row(0) = x;
  m.row(1) = z.cross(x);
  m.row(2) = z;
  return m;
}

// |cos| between line 0 and both others below which the orthogonal case
// (see SolveP3L) is taken.
constexpr double kOrthogonalCos = 1e-3;

Matrix3 Exp(const Vector3& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Matrix3::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

int SolveP3L(const P3LProblem& problem, std::vector<Rigid3>* cam_from_world,
             std::string* degeneracy) {
  return SolveP3L(problem, P3LOptions{}, cam_from_world, degeneracy);
}

int SolveP3L(const P3LProblem& problem, const P3LOptions& options,
             std::vector<Rigid3>* cam_from_world, std::string* degeneracy) {
  cam_from_world->clear();
  if (degeneracy) degeneracy->clear();
  auto degenerate = [&](const char* why) {
    if (degeneracy) *degeneracy = why;
    return -1;
  };

  std::array<Vector3, 3> v, n;
  for (int i = 0; i < 3; ++i) {
    const double nv = problem.directions[i].norm(), nn = problem.plane_normals[i].norm();
    if (!problem.points[i].allFinite() || !std::isfinite(nv) || !std::isfinite(nn)) {
      return degenerate("non-finite input");
    }
    if (nv < 1e-12) return degenerate("zero model direction (zero-length edge)");
    if (nn < 1e-12) return degenerate("zero interpretation-plane normal (zero-length segment)");
    v[i] = problem.directions[i] / nv;
    n[i] = problem.plane_normals[i] / nn;
  }
  // Parallel pairs: all three parallel is degenerate (the rotation about their
  // direction is free); exactly one pair has its own closed form.
  const double min_sin = std::sin(options.min_direction_angle_rad);
  int parallel_pairs = 0, pair_i = -1, pair_j = -1;
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (v[i].cross(v[j]).norm() < min_sin) {
        ++parallel_pairs;
        pair_i = i;
        pair_j = j;
      }
    }
  }
  if (parallel_pairs > 1) return degenerate("all three model directions are parallel");
  Matrix3 N;
  N << n[0].transpose(), n[1].transpose(), n[2].transpose();
  if (std::abs(N.determinant()) < options.min_plane_triple_product) {
    return degenerate(
        "interpretation planes share a line (concurrent or coincident image lines): "
        "translation undetermined");
  }
  const Matrix3 N_inv = N.inverse();
  if (parallel_pairs == 1) {
    const int k = 3 - pair_i - pair_j;
    if (SolveP3LTwoParallel(problem, v, n, pair_i, pair_j, k, N_inv, cam_from_world) < 0) {
      return degenerate("two parallel model directions on one image line: direction undetermined");
    }
    return static_cast<int>(cam_from_world->size());
  }

  const Matrix3 Rc = FrameWithThirdAxis(n[0]);  // n_0 -> e_z
  Matrix3 Rw = FrameWithThirdAxis(v[0]);        // v_0 -> e_z, then permute to e_x
  Rw = (Matrix3() << Rw.row(2), Rw.row(0), Rw.row(1)).finished();

  Linear A[2], B[2], D[2];
  for (int k = 0; k < 2; ++k) {
    const Vector3 np = Rc * n[k + 1], vp = Rw * v[k + 1];
    A[k] = Linear(vp.y() * np.y(), -vp.y() * np.x(), np.z() * vp.z());
    B[k] = Linear(-vp.z() * np.y(), vp.z() * np.x(), np.z() * vp.y());
    D[k] = Linear(vp.x() * np.x(), vp.x() * np.y(), 0);
  }
  const Quadratic hA0 = Homogenize(A[0]), hA1 = Homogenize(A[1]);
  const Quadratic hB0 = Homogenize(B[0]), hB1 = Homogenize(B[1]);
  const Quadratic hD0 = Homogenize(D[0]), hD1 = Homogenize(D[1]);
  const Quartic num_c = Mul(hB0, hD1) - Mul(hB1, hD0);
  const Quartic num_s = Mul(hA1, hD0) - Mul(hA0, hD1);
  const Quartic den = Mul(hA0, hB1) - Mul(hA1, hB0);
  // Lines 1 and 2 both (nearly) orthogonal to line 0, as in any box-shaped
  // site: then d_1 = d_2 = 0 and the eliminant is -D^2, whose roots are
  // double and get lost to rounding. Solve D = 0 instead (a quartic), take
  // both signs of the null vector (C, S), and let Gauss-Newton absorb the
  // small d_i neglected.
  const bool orthogonal = std::abs(v[0].dot(v[1])) < kOrthogonalCos &&
                          std::abs(v[0].dot(v[2])) < kOrthogonalCos;
  Octic poly = Square(num_c) + Square(num_s) - Square(den);
  int degree = 8;
  if (orthogonal) {
    poly.setZero();
    poly.head<5>() = den;
    degree = 4;
  }
  if (poly.cwiseAbs().maxCoeff() < 1e-10) {
    return degenerate("rotation not determined: the degree-8 eliminant vanishes identically");
  }

  // (c, s) candidates from both halves of the half-angle line.
  double roots[2 * 8];
  int num_roots = RealPolynomialRoots(poly.data(), degree, -1, 1, roots);
  double reversed[9];
  for (int i = 0; i <= degree; ++i) reversed[i] = poly[degree - i];
  const int num_reversed = RealPolynomialRoots(reversed, degree, -1, 1, roots + num_roots);
  Eigen::Vector2d cs[16];
  for (int i = 0; i < num_roots; ++i) {
    const double u = roots[i], h = 1 + u * u;
    cs[i] = Eigen::Vector2d((1 - u * u) / h, 2 * u / h);
  }
  for (int i = num_roots; i < num_roots + num_reversed; ++i) {
    const double w = roots[i], h = 1 + w * w;
    cs[i] = Eigen::Vector2d((w * w - 1) / h, 2 * w / h);
  }
  num_roots += num_reversed;

  const Matrix3 Rc_t = Rc.transpose();
  Matrix3 rotations[16];  // accepted so far, for de-duplication
  int num_rotations = 0;
  const int num_candidates = orthogonal ? 2 * num_roots : num_roots;
  const int polish_iterations = orthogonal ? options.polish_iterations + 4 : options.polish_iterations;
  for (int candidate = 0; candidate < num_candidates; ++candidate) {
    const int r = orthogonal ? candidate / 2 : candidate;
    const Eigen::Vector3d m(cs[r].x(), cs[r].y(), 1.0);
    const double a0 = A[0].dot(m), a1 = A[1].dot(m), b0 = B[0].dot(m), b1 = B[1].dot(m);
    double C, S;
    if (orthogonal) {
      // Null vector of [a0 b0; a1 b1] from its better-conditioned row.
      const bool first = std::hypot(a0, b0) >= std::hypot(a1, b1);
      const double a = first ? a0 : a1, b = first ? b0 : b1, norm = std::hypot(a, b);
      if (norm < 1e-14) continue;
      const double sign = candidate % 2 == 0 ? 1.0 : -1.0;
      C = sign * b / norm;
      S = -sign * a / norm;
    } else {
      const double d0 = D[0].dot(m), d1 = D[1].dot(m);
      const double det = a0 * b1 - a1 * b0;
      const double nc = b0 * d1 - b1 * d0, ns = a1 * d0 - a0 * d1;
      const double norm = std::hypot(nc, ns);
      if (det == 0 || norm < 1e-14) continue;  // (C, S) undetermined at this root
      const double sign = det > 0 ? 1.0 : -1.0;
      C = sign * nc / norm;
      S = sign * ns / norm;
    }
    const double c = m.x(), s = m.y();
    Matrix3 Rz, Rx;
    Rz << c, -s, 0, s, c, 0, 0, 0, 1;
    Rx << 1, 0, 0, 0, C, -S, 0, S, C;
    Matrix3 R = Rc_t * Rz * Rx * Rw;

    // Gauss-Newton on r_i = n_i . R v_i with R <- Exp(delta) R:
    // dr_i / d delta = (R v_i x n_i)^T.
    Eigen::Vector3d res;
    for (int it = 0;; ++it) {
      Matrix3 J;
      for (int i = 0; i < 3; ++i) {
        const Vector3 w = R * v[i];
        res[i] = n[i].dot(w);
        J.row(i) = w.cross(n[i]).transpose();
      }
      // Already at rounding level: a Gauss-Newton step would not improve it.
      if (it >= polish_iterations || res.cwiseAbs().maxCoeff() < 1e-15) break;
      const double det_j = J.determinant();
      if (std::abs(det_j) < 1e-12) break;  // singular solution: keep as is
      R = Exp(-(J.inverse() * res)) * R;
    }
    if (res.cwiseAbs().maxCoeff() > options.max_constraint_residual) continue;
    bool duplicate = false;
    for (int k = 0; k < num_rotations; ++k) duplicate |= (R - rotations[k]).squaredNorm() < 1e-16;
    if (duplicate) continue;
    rotations[num_rotations++] = R;

    Vector3 rhs;
    for (int i = 0; i < 3; ++i) rhs[i] = -n[i].dot(R * problem.points[i]);
    cam_from_world->emplace_back(R, N_inv * rhs);
  }
  return static_cast<int>(cam_from_world->size());
}

namespace {

// Liang-Barsky: does the segment a-b meet the rectangle [0, w] x [0, h]?
bool SegmentMeetsImage(const Vector2& a, const Vector2& b, double w, double h) {
  double t0 = 0, t1 = 1;
  const Vector2 d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x(), w - a.x(), a.y(), h - a.y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  return true;
}

// Length of the overlap between the orthogonal projection of the segment
// s1-s2 onto the line of q1-q2 and the piece q1-q2 itself.
double OverlapLength(const Vector2& q1, const Vector2& q2, const Vector2& s1, const Vector2& s2) {
  const double length = (q2 - q1).norm();
  if (!(length > 0) || !std::isfinite(length)) return 0;
  const Vector2 dir = (q2 - q1) / length;
  const double t1 = dir.dot(s1 - q1), t2 = dir.dot(s2 - q1);
  return std::max(0.0, std::min(length, std::max(t1, t2)) - std::max(0.0, std::min(t1, t2)));
}

}  // namespace

bool PassesP3LFilters(const Camera& camera, const Rigid3& cam_from_world,
                      const std::array<LineMatch, 3>& matches, const P3LFilterOptions& options) {
  // Points closer to the camera plane than this (metres) count as behind it.
  constexpr double kNearZ = 1e-6;
  for (const LineMatch& m : matches) {
    Vector3 X1 = cam_from_world * m.P1, X2 = cam_from_world * m.P2;
    const bool front1 = X1.z() > kNearZ, front2 = X2.z() > kNearZ;
    if (!front1 && !front2) {
      // Nothing of the edge is in front: it can be neither seen nor overlap.
      if (options.require_in_front || options.require_visible || options.require_overlap) {
        return false;
      }
      continue;
    }
    // Keep the part in front of the camera (an edge may pass beside it).
    if (!front1) X1 = X2 + (X1 - X2) * ((X2.z() - kNearZ) / (X2.z() - X1.z()));
    if (!front2) X2 = X1 + (X2 - X1) * ((X1.z() - kNearZ) / (X1.z() - X2.z()));
    const Vector2 q1 = camera.ProjectIdeal(X1), q2 = camera.ProjectIdeal(X2);
    if (options.require_visible && !SegmentMeetsImage(q1, q2, camera.width, camera.height)) {
      return false;
    }
    const double overlap = OverlapLength(q1, q2, m.s1, m.s2);
    // An edge partly behind the camera is "in front" when its matched part is.
    if (options.require_in_front && !(front1 && front2) && !(overlap > 0)) return false;
    if (options.require_overlap) {
      const double needed = options.min_overlap_fraction * (m.s2 - m.s1).norm();
      if (!(overlap > 0) || overlap < needed) return false;
    }
  }
  return true;
}

}  // namespace ulysse
