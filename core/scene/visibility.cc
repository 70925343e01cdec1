// Edge visibility at a pose, exact up to floating point: every clip is done on
// the edge's 3D parameter s in [0, 1] (x(s) = X1 + s (X2 - X1)).
//  - near plane and image rectangle: the image borders (grown by the margin)
//    are planes through the camera centre, so both are half-spaces in the
//    camera frame, linear in s;
//  - occlusion by a face F: x(s) is hidden iff it lies beyond F's plane (on
//    the side away from the camera) and its projection falls inside F's
//    projected polygon (F clipped just in front of the camera centre). The
//    first is a half-space (an interval of s); the second is found in the
//    image by cutting the projected sub-segment with F's sides, and mapped
//    back to s by the perspective-correct inverse.
// Hidden intervals are merged and their complement gives the visible pieces.
#include "core/scene/visibility.h"

#include <algorithm>
#include <cmath>

namespace ulysse {
namespace {

// Faces are clipped at this depth (metres) rather than at the near plane, so
// that a face part closer than the near plane still hides what is behind it.
constexpr double kFaceClipZ = 1e-6;

struct ProjectedFace {
  Vector3 normal;  // camera frame; plane normal . x = d
  double d = 0;
  bool front = false;  // the camera is on the side the normal points to
  bool occluder = false;
  std::vector<Vector2> polygon;  // ideal pixels
  Vector2 lo, hi;                // bounding box of polygon
};

// Keeps the part of [s0, s1] where h0 + s (h1 - h0) >= 0 (h0 = h(0), h1 = h(1)).
bool ClipHalfSpace(double h0, double h1, double* s0, double* s1) {
  const double dh = h1 - h0;
  if (dh == 0) return h0 >= 0;
  const double s = -h0 / dh;
  if (dh > 0) *s0 = std::max(*s0, s);
  else *s1 = std::min(*s1, s);
  return *s0 < *s1;
}

bool InsidePolygon(const Vector2& p, const std::vector<Vector2>& poly) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vector2& a = poly[i];
    const Vector2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

// VisibleEdge::face_side of edge `e` (camera-frame ends A, B). A face's
// interior lies left of each of its sides walked in winding order, seen from
// its normal: n x (side direction) points into it. In the image, q lies left
// of the projected A -> B when (A x B) . q > 0 (pinhole, both in front).
// *crease: camera-facing faces on both sides.
int FaceSide(const SiteModel& model, const ModelEdge& e, const std::vector<ProjectedFace>& faces,
             const Vector3& A, const Vector3& B, bool* crease) {
  const Vector3 m = A.cross(B);
  int left = 0, right = 0;
  for (int f : e.faces) {
    const ProjectedFace& pf = faces[f];
    const std::vector<int>& poly = model.faces[f].vertices;
    if (!pf.front || poly.size() < 3) continue;
    double along = 0;  // +1: the face walks v1 -> v2, -1: v2 -> v1
    for (size_t k = 0; k < poly.size() && along == 0; ++k) {
      const int a = poly[k], b = poly[(k + 1) % poly.size()];
      if (a == e.v1 && b == e.v2) along = 1;
      if (a == e.v2 && b == e.v1) along = -1;
    }
    if (along == 0) continue;
    const double side = m.dot(pf.normal.cross(along * (B - A)));
    if (side > 0) ++left;
    if (side < 0) ++right;
  }
  *crease = left > 0 && right > 0;
  if (left > 0 && right == 0) return 1;
  if (right > 0 && left == 0) return -1;
  return 0;
}

}  // namespace

std::vector<VisibleEdge> VisibleEdges(const SiteModel& model, const Camera& camera, const Rigid3& cam_from_world,
                                      const VisibilityOptions& options) {
  std::vector<VisibleEdge> out;
  const Matrix3 R = cam_from_world.RotationMatrix();
  const Vector3& t = cam_from_world.translation;
  const double fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy;
  auto project = [&](const Vector3& x) { return Vector2(fx * x.x() / x.z() + cx, fy * x.y() / x.z() + cy); };

  std::vector<Vector3> cam(model.vertices.size());
  for (size_t i = 0; i < cam.size(); ++i) cam[i] = R * model.vertices[i] + t;

  std::vector<ProjectedFace> faces(model.faces.size());
  std::vector<Vector3> clipped;
  for (size_t f = 0; f < faces.size(); ++f) {
    const ModelFace& mf = model.faces[f];
    ProjectedFace& pf = faces[f];
    if (mf.vertices.size() < 3) continue;
    pf.normal = R * mf.normal;
    pf.d = pf.normal.dot(cam[mf.vertices[0]]);
    pf.front = pf.d < 0;
    if (!options.occlusion || std::abs(pf.d) < 1e-12) continue;  // edge-on planes hide nothing
    // Sutherland-Hodgman against z >= kFaceClipZ.
    clipped.clear();
    const size_t n = mf.vertices.size();
    for (size_t k = 0; k < n; ++k) {
      const Vector3& a = cam[mf.vertices[k]];
      const Vector3& b = cam[mf.vertices[(k + 1) % n]];
      const bool ina = a.z() >= kFaceClipZ, inb = b.z() >= kFaceClipZ;
      if (ina) clipped.push_back(a);
      if (ina != inb) clipped.push_back(a + (kFaceClipZ - a.z()) / (b.z() - a.z()) * (b - a));
    }
    if (clipped.size() < 3) continue;
    pf.polygon.resize(clipped.size());
    pf.lo = Vector2::Constant(1e300);
    pf.hi = Vector2::Constant(-1e300);
    for (size_t k = 0; k < clipped.size(); ++k) {
      pf.polygon[k] = project(clipped[k]);
      pf.lo = pf.lo.cwiseMin(pf.polygon[k]);
      pf.hi = pf.hi.cwiseMax(pf.polygon[k]);
    }
    pf.occluder = true;
  }

  const bool clip_image = camera.width > 0 && camera.height > 0;
  const double m = options.image_margin_px;
  std::vector<std::pair<double, double>> hidden;
  std::vector<double> cuts;
  for (const ModelEdge& e : model.edges) {
    if (options.cull_back_faces && !e.faces.empty()) {
      bool any_front = false;
      for (int f : e.faces) any_front = any_front || faces[f].front;
      if (!any_front) continue;
    }
    const Vector3& A = cam[e.v1];
    const Vector3& B = cam[e.v2];
    double s0 = 0, s1 = 1;
    // h(x) >= 0 for: z >= near, and u, v inside [-m, W + m] x [-m, H + m].
    auto clip = [&](const Vector3& a, double b) { return ClipHalfSpace(a.dot(A) + b, a.dot(B) + b, &s0, &s1); };
    if (!clip(Vector3(0, 0, 1), -options.near_plane)) continue;
    if (clip_image && !(clip(Vector3(fx, 0, cx + m), 0) && clip(Vector3(-fx, 0, camera.width + m - cx), 0) &&
                        clip(Vector3(0, fy, cy + m), 0) && clip(Vector3(0, -fy, camera.height + m - cy), 0))) {
      continue;
    }
    const Vector3 D = B - A;
    bool crease = false;
    const int face_side = FaceSide(model, e, faces, A, B, &crease);

    hidden.clear();
    if (options.occlusion) {
      const Vector2 e0 = project(A + s0 * D), e1 = project(A + s1 * D);
      const Vector2 elo = e0.cwiseMin(e1), ehi = e0.cwiseMax(e1);
      for (size_t f = 0; f < faces.size(); ++f) {
        const ProjectedFace& pf = faces[f];
        if (!pf.occluder) continue;
        if (pf.lo.x() > ehi.x() || pf.lo.y() > ehi.y() || pf.hi.x() < elo.x() || pf.hi.y() < elo.y()) continue;
        if (std::find(e.faces.begin(), e.faces.end(), static_cast<int>(f)) != e.faces.end()) continue;
        // Beyond the plane: sign(d) (n.x - d) > tol.
        const double sd = pf.d > 0 ? 1 : -1;
        const double tol = 1e-9 * (1 + std::abs(pf.d));
        double a = s0, b = s1;
        if (!ClipHalfSpace(sd * (pf.normal.dot(A) - pf.d) - tol, sd * (pf.normal.dot(B) - pf.d) - tol, &a, &b)) {
          continue;
        }
        const Vector3 Pa = A + a * D, Pb = A + b * D;
        const Vector2 pa = project(Pa), pb = project(Pb);
        const Vector2 lo = pa.cwiseMin(pb), hi = pa.cwiseMax(pb);
        if (pf.lo.x() > hi.x() || pf.lo.y() > hi.y() || pf.hi.x() < lo.x() || pf.hi.y() < lo.y()) continue;
        // Image parameters u in [0, 1] where pa -> pb crosses the polygon's sides.
        const Vector2 dp = pb - pa;
        cuts.assign({0.0, 1.0});
        const size_t n = pf.polygon.size();
        for (size_t k = 0; k < n; ++k) {
          const Vector2& q0 = pf.polygon[k];
          const Vector2 dq = pf.polygon[(k + 1) % n] - q0;
          const double den = dp.x() * dq.y() - dp.y() * dq.x();
          if (den == 0) continue;
          const Vector2 w = q0 - pa;
          const double u = (w.x() * dq.y() - w.y() * dq.x()) / den;
          const double v = (w.x() * dp.y() - w.y() * dp.x()) / den;
          if (u > 0 && u < 1 && v >= 0 && v <= 1) cuts.push_back(u);
        }
        std::sort(cuts.begin(), cuts.end());
        const double za = Pa.z(), zb = Pb.z();
        auto to_s = [&](double u) { return a + (b - a) * (u * za / ((1 - u) * zb + u * za)); };
        for (size_t k = 0; k + 1 < cuts.size(); ++k) {
          if (cuts[k + 1] - cuts[k] < 1e-12) continue;
          if (!InsidePolygon(pa + 0.5 * (cuts[k] + cuts[k + 1]) * dp, pf.polygon)) continue;
          hidden.push_back({to_s(cuts[k]), to_s(cuts[k + 1])});
        }
      }
      std::sort(hidden.begin(), hidden.end());
    }

    // Visible = [s0, s1] minus the union of hidden intervals.
    const Vector3& W1 = model.vertices[e.v1];
    const Vector3 WD = model.vertices[e.v2] - W1;
    auto emit = [&](double from, double to) {
      if (to <= from) return;
      VisibleEdge piece;
      piece.edge_id = e.id;
      piece.P1 = W1 + from * WD;
      piece.P2 = W1 + to * WD;
      piece.p1 = project(A + from * D);
      piece.p2 = project(A + to * D);
      piece.face_side = face_side;
      piece.crease = crease;
      if ((piece.p2 - piece.p1).norm() < options.min_length_px) return;
      out.push_back(piece);
    };
    double from = s0;
    for (const auto& [h0, h1] : hidden) {
      if (h1 <= from) continue;
      if (h0 >= s1) break;
      emit(from, std::min(h0, s1));
      from = std::max(from, h1);
    }
    if (from < s1) emit(from, s1);
  }
  return out;
}

}  // namespace ulysse
