#include "core/tracking/relocalizer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "core/base/format.h"
#include "core/base/stopwatch.h"
#include "core/estimators/p3l.h"
#include "core/scene/visibility.h"
#include "core/tracking/m4_refine.h"
#include "core/tracking/motion_params.h"
#include "core/tracking/oriented_distance.h"
#include "core/tracking/solution_separation.h"

namespace ulysse {

const char* ToString(RelocalizeStatus status) {
  switch (status) {
    case RelocalizeStatus::kOk: return "OK";
    case RelocalizeStatus::kAmbiguous: return "AMBIGUOUS";
    case RelocalizeStatus::kFailed: return "FAILED";
  }
  return "?";
}

namespace {

using Clock = SteadyClock;
double MsSince(Clock::time_point t) { return MillisecondsSince(t); }

// The level frame at heading 0: x right, y = -up, z forward; for up = +y,
// forward is -z (the simulator's heading convention).
Matrix3 LevelAtHeadingZero(const Vector3& up_in) {
  const Vector3 up = up_in.normalized();
  Vector3 forward = -Vector3::UnitZ() - up * (-Vector3::UnitZ()).dot(up);
  if (forward.norm() < 1e-6) forward = Vector3::UnitX() - up * up.x();
  forward.normalize();
  Matrix3 A;
  A.col(1) = -up;
  A.col(2) = forward;
  A.col(0) = A.col(1).cross(A.col(2));
  return A;
}

Matrix3 WorldFromLevel(const Vector3& up, double heading_deg) {
  return AxisAngle(up.normalized(), -Deg2Rad(heading_deg)) * LevelAtHeadingZero(up);
}

}  // namespace

double ExplanationScore(double support_px, double visible_length_px, double precision_exponent) {
  if (!(support_px > 0) || !(visible_length_px > 0)) return 0.0;
  return support_px * std::pow(std::min(1.0, support_px / visible_length_px), precision_exponent);
}

PoseHypothesis HypothesisOf(const M4Outcome& e, double precision_exponent) {
  PoseHypothesis h;
  if (!e.valid) return h;
  h.world_from_cam = e.cam_from_world.Inverse();
  h.support_px = e.support_px;
  h.matches = static_cast<int>(e.matches.size());
  h.mean_error_px = e.summary.mean_error_px;
  h.coverage = e.coverage;
  h.visible_length_px = e.visible_length_px;
  h.score = ExplanationScore(e.support_px, e.visible_length_px, precision_exponent);
  return h;
}

PoseHypothesis Relocalizer::Hypothesis(const M4Outcome& e) const {
  return HypothesisOf(e, config_.relocalization.precision_exponent);
}

CameraLevel LevelOfPose(const Rigid3& world_from_cam, const Vector3& up) {
  const Matrix3 A = MotionFrame(world_from_cam, MotionModel::kPlanar, up);
  CameraLevel level;
  level.height_m = world_from_cam.translation.dot(up.normalized());
  level.level_from_cam = Eigen::Quaterniond(A.transpose() * world_from_cam.RotationMatrix()).normalized();
  return level;
}

CameraLevel LevelOfMount(const Rigid3& robot_from_cam) { return LevelOfPose(robot_from_cam, Vector3::UnitY()); }

std::optional<CameraLevel> CameraLevelOfSequence(const Sequence& seq) {
  if (seq.robot_from_cam) return LevelOfMount(*seq.robot_from_cam);
  if (seq.initial_world_from_cam) return LevelOfPose(*seq.initial_world_from_cam, seq.up);
  return std::nullopt;
}

Rigid3 PoseFromLevel(const CameraLevel& level, const Vector3& up_in, const Vector3& centre, double heading_deg) {
  const Vector3 up = up_in.normalized();
  const Matrix3 R = WorldFromLevel(up, heading_deg) * level.level_from_cam.toRotationMatrix();
  const Vector3 c = centre - up * centre.dot(up) + up * level.height_m;
  return Rigid3(R, c);
}

Rigid3 WithLevel(const Rigid3& world_from_cam, const CameraLevel& level, const Vector3& up_in) {
  const Vector3 up = up_in.normalized();
  const Matrix3 world_from_level = MotionFrame(world_from_cam, MotionModel::kPlanar, up);
  const Vector3& c = world_from_cam.translation;
  return Rigid3(world_from_level * level.level_from_cam.toRotationMatrix(), c - up * c.dot(up) + up * level.height_m);
}

Relocalizer::Relocalizer(std::shared_ptr<const SiteModel> model, Camera camera, MotionSpec motion,
                         std::optional<CameraLevel> level, TrackerConfig config, RelocalizeOptions options)
    : model_(std::move(model)), camera_(camera), motion_(motion), level_(level), config_(std::move(config)),
      options_(options) {
  if (!model_ || model_->vertices.empty()) return;
  site_min_ = site_max_ = model_->vertices.front();
  for (const Vector3& v : model_->vertices) {
    site_min_ = site_min_.cwiseMin(v);
    site_max_ = site_max_.cwiseMax(v);
  }
  StructureSymmetryOptions so;
  so.planar = motion_.model == MotionModel::kPlanar;
  so.up = motion_.up;
  symmetries_ = FindStructureSymmetries(*model_, so);
  if (motion_.model != MotionModel::kPlanar) return;
  // Vertical edges, merged when they share a floor position (the front and
  // back of a thin door, stacked pieces of one upright).
  const Vector3 up = motion_.up.normalized();
  const Matrix3 A = LevelAtHeadingZero(up);
  const Vector3 e1 = A.col(0), e2 = -A.col(2);
  for (const ModelEdge& e : model_->edges) {
    const Vector3 a = model_->vertices[e.v1], b = model_->vertices[e.v2];
    const Vector3 d = b - a;
    const double length = d.norm();
    if (length < 0.2 || std::abs(d.dot(up)) < length * std::cos(Deg2Rad(1.0))) continue;
    const Vector3 mid = 0.5 * (a + b);
    VerticalLine line{Vector2(mid.dot(e1), mid.dot(e2)), std::min(a.dot(up), b.dot(up)),
                      std::max(a.dot(up), b.dot(up)), {}};
    for (int f : e.faces) {
      const Vector3& n = model_->faces[f].normal;
      const Vector2 nf(n.dot(e1), n.dot(e2));
      if (nf.norm() > 0.1) line.face_normals.push_back(nf.normalized());
    }
    const bool free_line = e.faces.empty() || line.face_normals.empty();
    bool merged = false;
    for (VerticalLine& v : verticals_) {
      if ((v.floor - line.floor).norm() < 0.03) {
        v.low = std::min(v.low, line.low);
        v.high = std::max(v.high, line.high);
        if (free_line || v.face_normals.empty()) {
          v.face_normals.clear();
        } else {
          v.face_normals.insert(v.face_normals.end(), line.face_normals.begin(), line.face_normals.end());
        }
        merged = true;
        break;
      }
    }
    if (!merged) verticals_.push_back(line);
  }
}

std::optional<std::string> Relocalizer::Check() const {
  if (!model_) return std::string("no model");
  if (auto why = camera_.Validate()) return "camera: " + *why;
  if (motion_.model == MotionModel::kPlanar && !level_) {
    return std::string(
        "planar global localization needs the camera's height and tilt: the camera mount (robot_from_cam) "
        "or an initial pose to take them from");
  }
  if (motion_.model == MotionModel::kPlanar && verticals_.size() < 3) {
    return "the model has " + std::to_string(verticals_.size()) + " vertical edges; planar global localization "
           "needs at least 3";
  }
  return std::nullopt;
}

std::vector<PoseHypothesis> Relocalizer::PlanarCandidates(const FrameEvidence& ev, RelocalizeResult* result) const {
  const RelocalizeOptions& o = options_;
  const Vector3 up = motion_.up.normalized();
  const Matrix3 A0 = LevelAtHeadingZero(up);
  const Vector3 e1 = A0.col(0), e2 = -A0.col(2);
  const Matrix3 level_R_cam = level_->level_from_cam.toRotationMatrix();
  const double hc = level_->height_m;
  const double fx = camera_.fx, fy = camera_.fy, cx = camera_.cx, cy = camera_.cy;
  auto ray = [&](const Vector2& p) { return Vector3(level_R_cam * Vector3((p.x() - cx) / fx, (p.y() - cy) / fy, 1)); };

  // Image segments of vertical lines: their interpretation plane holds the
  // vertical, i.e. its normal is horizontal in the level frame.
  struct VerticalSegment {
    Vector3 bearing;  // horizontal unit direction, level frame
    double tan_low, tan_high;  // elevation of its ends (tangent, along up)
    double length;
    bool low_cut, high_cut;    // that end is at the image border (the edge may go on)
  };
  const double border = 4.0;
  auto at_border = [&](const Vector2& p) {
    return p.x() < border || p.y() < border || p.x() > camera_.width - border || p.y() > camera_.height - border;
  };
  std::vector<VerticalSegment> segs;
  const double sin_tol = std::sin(Deg2Rad(o.vertical_tolerance_deg));
  for (const Segment& s : ev.segments) {
    if (s.length < o.min_vertical_length_px) continue;
    const Vector3 r1 = ray(s.p1), r2 = ray(s.p2);
    const Vector3 n = r1.cross(r2).normalized();
    if (std::abs(n.y()) > sin_tol) continue;
    Vector3 d(n.z(), 0, -n.x());
    const Vector3 mid = r1 + r2;
    if (d.dot(mid) < 0) d = -d;
    if (d.norm() < 1e-9) continue;
    d.normalize();
    auto tan_el = [&](const Vector3& r) { return -r.y() / std::hypot(r.x(), r.z()); };
    const double t1 = tan_el(r1), t2 = tan_el(r2);
    const bool c1 = at_border(s.p1), c2 = at_border(s.p2);
    segs.push_back({d, std::min(t1, t2), std::max(t1, t2), s.length, t1 < t2 ? c1 : c2, t1 < t2 ? c2 : c1});
  }
  std::sort(segs.begin(), segs.end(), [](const auto& a, const auto& b) { return a.length > b.length; });
  if (static_cast<int>(segs.size()) > o.max_vertical_segments) segs.resize(o.max_vertical_segments);
  result->vertical_segments = static_cast<int>(segs.size());
  if (segs.size() < 3) return {};

  // The vote: floor cells over the site, one grid per heading.
  const double cell = o.cell_m;
  Vector2 lo_c(model_->vertices.front().dot(e1), model_->vertices.front().dot(e2));
  Vector2 hi_c = lo_c;
  for (const Vector3& v : model_->vertices) {
    const Vector2 f(v.dot(e1), v.dot(e2));
    lo_c = lo_c.cwiseMin(f);
    hi_c = hi_c.cwiseMax(f);
  }
  lo_c -= Vector2(0.5, 0.5);
  hi_c += Vector2(0.5, 0.5);
  const int nx = std::max(1, static_cast<int>(std::ceil((hi_c.x() - lo_c.x()) / cell)));
  const int nz = std::max(1, static_cast<int>(std::ceil((hi_c.y() - lo_c.y()) / cell)));
  // Each segment adds at most once per cell, with the weight of its most
  // precise correspondence there: 1 / (length of its ray in metres + 0.5),
  // so that a segment spanning a whole edge (a short ray) outweighs one in
  // its middle (which fits at any distance).
  std::vector<float> count(static_cast<size_t>(nx) * nz);
  std::vector<uint16_t> stamp(count.size());
  std::vector<float> stamp_weight(count.size());
  std::vector<size_t> touched;  // cells voted at this heading (reset and scanned, not the whole grid)
  const double tan_tol = 0.01 + 2.0 / std::max(fx, fy);
  const double sin_half_bin = std::sin(Deg2Rad(0.5 * o.heading_step_deg));

  // Every (segment, line) pair and the distances at which the segment's ends
  // are the line's ends (where an edge usually stops being seen: the floor,
  // a lintel, the top of a cabinet). Independent of the heading.
  struct Pairing {
    int segment;
    const VerticalLine* line;
    float from[2], to[2], weight[2];
    int spans;
  };
  std::vector<Pairing> pairings;
  for (size_t si = 0; si < segs.size(); ++si) {
    const VerticalSegment& s = segs[si];
    for (const VerticalLine& v : verticals_) {
      // Distances at which the line's span contains the segment's.
      double lmin = 0.3, lmax = o.max_range_m;
      const double top = s.tan_high - tan_tol, bottom = s.tan_low + tan_tol;
      if (top > 0) {
        if (v.high <= hc) continue;
        lmax = std::min(lmax, (v.high - hc) / top);
      } else if (v.high < hc) {
        lmin = std::max(lmin, (hc - v.high) / std::max(1e-9, -top));
      }
      if (bottom < 0) {
        if (v.low >= hc) continue;
        lmax = std::min(lmax, (hc - v.low) / -bottom);
      } else if (v.low > hc) {
        lmin = std::max(lmin, (v.low - hc) / std::max(1e-9, bottom));
      }
      if (!(lmin < lmax)) continue;
      auto end_distance = [&](double tan, double height, bool cut) {
        if (cut || std::abs(tan) < 0.02) return -1.0;
        const double l = (height - hc) / tan;
        return l >= lmin * 0.97 && l <= lmax * 1.03 ? l : -1.0;
      };
      const double l_top = end_distance(s.tan_high, v.high, s.high_cut);
      const double l_bottom = end_distance(s.tan_low, v.low, s.low_cut);
      Pairing p{static_cast<int>(si), &v, {0, 0}, {0, 0}, {0, 0}, 0};
      auto add = [&](double a, double b, float w) {
        p.from[p.spans] = static_cast<float>(std::max(lmin, a));
        p.to[p.spans] = static_cast<float>(std::min(lmax, b));
        p.weight[p.spans] = w;
        ++p.spans;
      };
      auto around = [&](double l, double tan) {
        const double d = l * tan_tol / std::max(0.02, std::abs(tan)) + 0.5 * cell;
        add(l - d, l + d, 1.0f);
      };
      // Both ends agree: twice the weight.
      if (l_top > 0 && l_bottom > 0 && std::abs(l_top - l_bottom) < 0.06 * std::max(l_top, l_bottom) + cell) {
        add(std::min(l_top, l_bottom) - cell, std::max(l_top, l_bottom) + cell, 2.0f);
      } else {
        if (l_top > 0) around(l_top, s.tan_high);
        if (l_bottom > 0) around(l_bottom, s.tan_low);
      }
      if (p.spans > 0) pairings.push_back(p);
    }
  }

  struct Peak {
    float votes;
    double heading;
    Vector2 floor;
  };
  std::vector<Peak> peaks;
  const int headings = std::max(1, static_cast<int>(std::lround(360.0 / o.heading_step_deg)));
  std::vector<Vector2> bearing(segs.size());
  for (int hi = 0; hi < headings; ++hi) {
    const double heading = hi * o.heading_step_deg;
    const Matrix3 W = WorldFromLevel(up, heading);
    for (size_t si = 0; si < segs.size(); ++si) {
      const Vector3 dw = W * segs[si].bearing;
      bearing[si] = Vector2(dw.dot(e1), dw.dot(e2));
    }
    for (const size_t idx : touched) {
      count[idx] = 0.0f;
      stamp[idx] = 0;
    }
    touched.clear();
    for (const Pairing& p : pairings) {
      const Vector2& u = bearing[p.segment];
      // Seen only from in front of one of its faces: the camera at P - l u
      // is in front of a face of normal n when u . n < 0.
      if (!p.line->face_normals.empty()) {
        bool facing = false;
        for (const Vector2& n : p.line->face_normals) facing = facing || u.dot(n) < 0;
        if (!facing) continue;
      }
      const Vector2 side(-u.y(), u.x());
      const uint16_t mark = static_cast<uint16_t>(p.segment + 1);
      // The camera is on the ray from the line back along the bearing.
      for (int sp = 0; sp < p.spans; ++sp) {
        const float weight = p.weight[sp];
        for (double l = p.from[sp]; l <= p.to[sp] + 1e-9; l += 0.7 * cell) {
          const Vector2 c = p.line->floor - l * u;
          const int spread = static_cast<int>(std::max(0.5 * cell, l * sin_half_bin) / cell + 0.5);
          for (int k = -spread; k <= spread; ++k) {
            const Vector2 q = c + side * (k * cell);
            const int ix = static_cast<int>((q.x() - lo_c.x()) / cell);
            const int iz = static_cast<int>((q.y() - lo_c.y()) / cell);
            if (ix < 0 || iz < 0 || ix >= nx || iz >= nz) continue;
            const size_t idx = static_cast<size_t>(iz) * nx + ix;
            if (stamp[idx] == mark) {
              if (weight > stamp_weight[idx]) {
                count[idx] += weight - stamp_weight[idx];
                stamp_weight[idx] = weight;
              }
              continue;
            }
            if (stamp[idx] == 0) touched.push_back(idx);
            stamp[idx] = mark;
            stamp_weight[idx] = weight;
            count[idx] += weight;
          }
        }
      }
    }
    // Local maxima of this heading.
    for (const size_t idx : touched) {
      {
        const int iz = static_cast<int>(idx / nx), ix = static_cast<int>(idx % nx);
        const float c = count[idx];
        if (c < o.min_votes) continue;
        bool is_max = true;
        for (int dz = -1; dz <= 1 && is_max; ++dz)
          for (int dx = -1; dx <= 1 && is_max; ++dx) {
            if (!dx && !dz) continue;
            const int x = ix + dx, z = iz + dz;
            if (x < 0 || z < 0 || x >= nx || z >= nz) continue;
            const float n = count[static_cast<size_t>(z) * nx + x];
            if (n > c || (n == c && (dz < 0 || (dz == 0 && dx < 0)))) is_max = false;
          }
        if (is_max) {
          peaks.push_back({c, heading, Vector2(lo_c.x() + (ix + 0.5) * cell, lo_c.y() + (iz + 0.5) * cell)});
        }
      }
    }
  }
  result->votes = 0;
  for (const Peak& p : peaks) result->votes = std::max(result->votes, static_cast<int>(p.votes));
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.votes > b.votes; });
  // Rank the strongest peaks by the oriented distance score.
  const OrientedDistance od(ev.segments, camera_.width, camera_.height);
  VisibilityOptions vis;
  std::vector<PoseHypothesis> out;
  const size_t scored = std::min<size_t>(peaks.size(), 400);
  for (size_t i = 0; i < scored; ++i) {
    const Peak& p = peaks[i];
    const Vector3 centre = e1 * p.floor.x() + e2 * p.floor.y();
    const Rigid3 pose = PoseFromLevel(*level_, up, centre, p.heading);
    const auto visible = VisibleEdges(*model_, camera_, pose.Inverse(), vis);
    PoseHypothesis h;
    h.world_from_cam = pose;
    h.votes = static_cast<int>(std::lround(10 * p.votes));
    h.support_px = od.ScorePose(visible, 6.0).explained;
    out.push_back(h);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.support_px > b.support_px; });
  return out;
}

std::vector<PoseHypothesis> Relocalizer::FreeCandidates(const FrameEvidence& ev, RelocalizeResult* result) const {
  const RelocalizeOptions& o = options_;
  const Clock::time_point t0 = Clock::now();
  std::vector<int> order(ev.segments.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return ev.segments[a].length > ev.segments[b].length; });
  if (static_cast<int>(order.size()) > o.free_segments) order.resize(o.free_segments);
  const int ns = static_cast<int>(order.size());
  const int ne = static_cast<int>(model_->edges.size());
  if (ns < 3 || ne < 3) return {};
  std::vector<Vector3> dir(ne);
  for (int i = 0; i < ne; ++i) {
    dir[i] = (model_->vertices[model_->edges[i].v2] - model_->vertices[model_->edges[i].v1]).normalized();
  }
  auto shares_vertex = [&](int a, int b, int c) {
    for (int va : {model_->edges[a].v1, model_->edges[a].v2}) {
      const bool in_b = va == model_->edges[b].v1 || va == model_->edges[b].v2;
      const bool in_c = va == model_->edges[c].v1 || va == model_->edges[c].v2;
      if (in_b && in_c) return true;
    }
    return false;
  };
  const OrientedDistance od(ev.segments, camera_.width, camera_.height);
  VisibilityOptions vis;
  P3LFilterOptions filters;
  std::vector<PoseHypothesis> out;
  std::vector<Rigid3> solutions;
  const double sin_min = std::sin(Deg2Rad(5.0));
  bool out_of_time = false;
  for (int i = 0; i < ns && !out_of_time; ++i)
    for (int j = i + 1; j < ns && !out_of_time; ++j)
      for (int k = j + 1; k < ns && !out_of_time; ++k) {
        const std::array<const Segment*, 3> s{&ev.segments[order[i]], &ev.segments[order[j]], &ev.segments[order[k]]};
        for (int a = 0; a < ne; ++a)
          for (int b = 0; b < ne; ++b) {
            if (b == a) continue;
            for (int c = 0; c < ne; ++c) {
              if (c == a || c == b) continue;
              if (dir[a].cross(dir[b]).norm() < sin_min && dir[a].cross(dir[c]).norm() < sin_min) continue;
              if (shares_vertex(a, b, c)) continue;
              std::array<LineMatch, 3> lines;
              const int ids[3] = {a, b, c};
              for (int t = 0; t < 3; ++t) {
                lines[t].edge_id = ids[t];
                lines[t].P1 = model_->vertices[model_->edges[ids[t]].v1];
                lines[t].P2 = model_->vertices[model_->edges[ids[t]].v2];
                lines[t].s1 = s[t]->p1;
                lines[t].s2 = s[t]->p2;
              }
              const P3LProblem problem = MakeP3LProblem(camera_, lines);
              const double triple = std::abs(
                  problem.plane_normals[0].dot(problem.plane_normals[1].cross(problem.plane_normals[2])));
              if (triple < 0.02) continue;
              if (SolveP3L(problem, &solutions) <= 0) continue;
              for (const Rigid3& cam_from_world : solutions) {
                if (!cam_from_world.IsFinite() || !PassesP3LFilters(camera_, cam_from_world, lines, filters)) {
                  continue;
                }
                const auto visible = VisibleEdges(*model_, camera_, cam_from_world, vis);
                const OrientedDistance::Score sc = od.ScorePose(visible, 4.0);
                if (sc.explained <= 0) continue;
                PoseHypothesis h;
                h.world_from_cam = cam_from_world.Inverse();
                h.support_px = sc.explained;
                h.votes = 1;
                out.push_back(h);
              }
            }
          }
        if (MsSince(t0) > o.free_time_budget_ms) out_of_time = true;
      }
  if (out_of_time) result->reason = "free search stopped at its time budget; ";
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.support_px > b.support_px; });
  // Keep the best of each distinct pose.
  std::vector<PoseHypothesis> distinct;
  for (const PoseHypothesis& h : out) {
    bool near = false;
    for (const PoseHypothesis& d : distinct) {
      near = near || !(PositionDistance(h.world_from_cam, d.world_from_cam) > 0.01 ||
                       RotationDistanceDeg(h.world_from_cam, d.world_from_cam) > 3.0);
    }
    if (!near) distinct.push_back(h);
    if (static_cast<int>(distinct.size()) >= 4 * o.max_refined) break;
  }
  return distinct;
}

RelocalizeResult Relocalizer::Run(std::vector<Segment> segments) const {
  return Run(FrameEvidence{model_.get(), &camera_, std::move(segments), {}, {}});
}

RelocalizeResult Relocalizer::Run(const FrameEvidence& evidence) const {
  const Clock::time_point t0 = Clock::now();
  RelocalizeResult result;
  result.segments = static_cast<int>(evidence.segments.size());
  if (auto why = Check()) {
    result.reason = *why;
    return result;
  }
  const bool planar = motion_.model == MotionModel::kPlanar;
  std::vector<PoseHypothesis> coarse =
      planar ? PlanarCandidates(evidence, &result) : FreeCandidates(evidence, &result);
  if (coarse.empty()) {
    result.reason += planar ? std::to_string(result.vertical_segments) +
                                  " vertical segments gave no place where 3 or more of them meet model edges"
                            : "no M1 solution fits the segments";
    result.time_ms = MsSince(t0);
    return result;
  }
  // Refine the best by M4 (planar M2 keeps the known height and tilt).
  FrameEvidence ev{evidence.model, evidence.camera, evidence.segments, {}, {}};
  M4RefineOptions m4 = MakeM4RefineOptions(config_, false, planar, motion_.up);
  m4.match.check_gradient = false;
  std::vector<std::pair<PoseHypothesis, M4Outcome>> refined;
  for (const PoseHypothesis& c : coarse) {
    if (static_cast<int>(refined.size()) >= options_.max_refined) break;
    bool near = false;
    for (const auto& [h, e] : refined) {
      near = near || !(PositionDistance(c.world_from_cam, h.world_from_cam) > 0.05 ||
                       RotationDistanceDeg(c.world_from_cam, h.world_from_cam) > 1.0);
    }
    if (near) continue;
    M4Outcome e = RefineM4(ev, c.world_from_cam, m4);
    PoseHypothesis h = c;
    if (e.valid) {
      h = Hypothesis(e);
      h.votes = c.votes;
    } else {
      h.support_px = 0;
    }
    refined.emplace_back(h, std::move(e));
  }
  // Distinct refined poses, best first (also into result.hypotheses).
  std::vector<std::pair<PoseHypothesis, M4Outcome>*> distinct;
  auto rank_distinct = [&]() {
    std::sort(refined.begin(), refined.end(),
              [](const auto& a, const auto& b) { return a.first.score > b.first.score; });
    distinct.clear();
    result.hypotheses.clear();
    for (auto& r : refined) {
      if (!(r.first.score > 0)) continue;
      bool near = false;
      for (auto* d : distinct) {
        near = near || !(PositionDistance(r.first.world_from_cam, d->first.world_from_cam) >
                             options_.distinct_distance_m ||
                         RotationDistanceDeg(r.first.world_from_cam, d->first.world_from_cam) >
                             options_.distinct_angle_deg);
      }
      if (!near) distinct.push_back(&r);
    }
    for (auto* d : distinct) result.hypotheses.push_back(d->first);
  };
  rank_distinct();
  if (distinct.empty()) {
    result.reason += "no hypothesis converged under M4 (" + std::to_string(refined.size()) + " refined)";
    result.time_ms = MsSince(t0);
    return result;
  }
  // The winner's images under the model's symmetries are refined too: when
  // the winner is a symmetric copy of the truth, the truth is one of them.
  {
    const Rigid3 winner = distinct.front()->first.world_from_cam;
    for (const StructureSymmetry& sym : symmetries_) {
      for (const Rigid3& S : sym.Moves()) {
        M4Outcome e = RefineM4(ev, S * winner, m4);
        if (!e.valid) continue;
        PoseHypothesis h = Hypothesis(e);
        refined.emplace_back(h, std::move(e));
      }
    }
    // Rank again over everything refined (pointers into `refined` moved:
    // reserve was not guaranteed).
    rank_distinct();
  }
  // The winner converges further: M4 again from it, with longer M2 runs.
  {
    M4RefineOptions polish = m4;
    polish.m2.max_iterations = 4 * m4.m2.max_iterations;
    M4Outcome e = RefineM4(ev, distinct.front()->first.world_from_cam, polish);
    PoseHypothesis polished = Hypothesis(e);
    if (e.valid && polished.score >= distinct.front()->first.score) {
      PoseHypothesis& h = distinct.front()->first;
      polished.votes = h.votes;
      h = polished;
      distinct.front()->second = std::move(e);
      result.hypotheses.front() = h;
    }
  }
  const PoseHypothesis& best = distinct.front()->first;
  const M4Outcome& best_m4 = distinct.front()->second;
  result.world_from_cam = best.world_from_cam;
  if (best_m4.summary.covariance_valid) {
    const double sigma = std::max(config_.integrity.pixel_sigma_floor, 1.25 * best_m4.summary.mean_error_px);
    result.covariance = best_m4.summary.covariance_unit_px * sigma * sigma;
  }
  const double ratio = distinct.size() > 1 ? distinct[1]->first.score / best.score : 0.0;
  result.runner_up_ratio = ratio;
  // The final winner's own symmetric copies.
  double symmetric_ratio = 0;
  std::optional<PoseHypothesis> symmetric_copy;
  for (const StructureSymmetry& sym : symmetries_) {
    for (const Rigid3& S : sym.Moves()) {
      const M4Outcome e = RefineM4(ev, S * best.world_from_cam, m4);
      if (!e.valid || best.score <= 0) continue;
      const Rigid3 pose = e.cam_from_world.Inverse();
      if (!(PositionDistance(pose, best.world_from_cam) > options_.distinct_distance_m ||
            RotationDistanceDeg(pose, best.world_from_cam) > options_.distinct_angle_deg)) {
        continue;
      }
      const PoseHypothesis copy = Hypothesis(e);
      if (copy.score / best.score > symmetric_ratio) {
        symmetric_ratio = copy.score / best.score;
        symmetric_copy = copy;
      }
    }
  }
  result.symmetric_ratio = symmetric_ratio;
  const double explained = best_m4.visible_length_px > 0 ? best.support_px / best_m4.visible_length_px : 0.0;
  MotionFilter sigma_of(motion_.model, motion_.up, config_.odometry, config_.constant_velocity);
  const double sp = sigma_of.PositionSigma(result.covariance);
  const double sr = sigma_of.RotationSigmaDeg(result.covariance);
  std::string why;
  bool only_imprecise = false;  // the fit passes every check but the sigma's
  if (best.matches < options_.min_matches)
    why = Format("%.0f matches (need %.0f)", best.matches, options_.min_matches);
  else if (best.mean_error_px > options_.max_error_px)
    why = Format("mean error %.2f px (OK needs <= %.2f)", best.mean_error_px, options_.max_error_px);
  else if (explained < options_.min_support_ratio)
    why = Format("the model explains %.0f%% of its visible length (OK needs %.0f%%)", 100 * explained,
                 100 * options_.min_support_ratio);
  else if (!best_m4.summary.covariance_valid || sp > config_.integrity.max_position_sigma_m ||
           sr > config_.integrity.max_rotation_sigma_deg) {
    why = Format("uncertain: sigma %.3f m, %.2f deg", sp, sr);
    only_imprecise = best.coverage >= config_.integrity.min_coverage_ok;
  }
  else if (best.coverage < config_.integrity.min_coverage_ok)
    why = Format("%.0f%% of the visible edges matched", 100 * best.coverage);
  // No odometry vets this pose: it must stay put without any of its doubtful
  // matches, and without any pair of those that pull it most.
  const bool rival_alike = ratio >= options_.ambiguity_ratio;
  const bool symmetric_alike = symmetric_ratio >= config_.relocalization.symmetric_ambiguity_ratio;
  if (why.empty() && !rival_alike && !symmetric_alike && config_.relocalization.separation_pairs_among > 0) {
    IntegrityOptions separation = config_.integrity;
    separation.leave_out_pairs_among = config_.relocalization.separation_pairs_among;
    result.separation = MeasureSolutionSeparation(best_m4, evidence.segments, camera_, m4.m2, separation,
                                                  config_.face_border);
    const SolutionSeparation& sep = result.separation;
    struct Refit {
      bool exceeds;
      const char* without;
      double m, deg;
    };
    for (const Refit& r : {Refit{sep.TwinsExceed(separation), "its matches beside a parallel line", sep.twin_shift_m,
                                 sep.twin_shift_deg},
                           Refit{sep.LeaveOutExceeds(separation), "one of its matches", sep.leave_out_shift_m,
                                 sep.leave_out_shift_deg},
                           Refit{sep.PairOutExceeds(separation), "two of its matches", sep.pair_out_shift_m,
                                 sep.pair_out_shift_deg}}) {
      if (!r.exceeds) continue;
      why = std::string("the pose rests on ") + r.without +
            Format(": without them it moves %.3f m, %.2f deg (OK needs <= %.3f m", r.m, r.deg,
                   separation.max_twin_shift_m) +
            Format(", %.2f deg)", separation.max_twin_shift_deg);
      break;
    }
    if (why.empty() && sep.TwinsUnchecked(separation)) why = TwinsUncheckedReason(sep, separation);
  }
  if (rival_alike) {
    result.status = RelocalizeStatus::kAmbiguous;
    result.reason += Format("%.0f distinct poses explain the image alike: the second %.2f m away explains %.0f%%",
                            static_cast<double>(std::count_if(distinct.begin(), distinct.end(),
                                                              [&](auto* d) {
                                                                return d->first.score >=
                                                                       options_.ambiguity_ratio * best.score;
                                                              })),
                            PositionDistance(distinct[1]->first.world_from_cam, best.world_from_cam), 100 * ratio) +
                     " of the best's score";
    if (!why.empty()) result.reason += "; and the best: " + why;
  } else if (symmetric_alike) {
    result.status = RelocalizeStatus::kAmbiguous;
    result.reason += Format("a symmetric copy of the best %.2f m and %.0f deg away explains %.0f%% of its score",
                            PositionDistance(symmetric_copy->world_from_cam, best.world_from_cam),
                            RotationDistanceDeg(symmetric_copy->world_from_cam, best.world_from_cam),
                            100 * symmetric_ratio);
    if (!why.empty()) result.reason += "; and the best: " + why;
    bool listed = false;
    for (const PoseHypothesis& h : result.hypotheses) {
      listed = listed || !(PositionDistance(h.world_from_cam, symmetric_copy->world_from_cam) >
                               options_.distinct_distance_m ||
                           RotationDistanceDeg(h.world_from_cam, symmetric_copy->world_from_cam) >
                               options_.distinct_angle_deg);
    }
    if (!listed) result.hypotheses.insert(result.hypotheses.begin() + 1, *symmetric_copy);
  } else if (!why.empty()) {
    result.status = RelocalizeStatus::kFailed;
    result.reason += "best hypothesis not good enough: " + why;
    // Only too loose (far edges, few of them): unique and fitting, for a
    // tracker to check over the next frames. Of 61 such answers on 672
    // frames of 33 runs, 60 were right.
    result.only_imprecise = only_imprecise;
  } else {
    result.status = RelocalizeStatus::kOk;
    result.reason += Format("%.0f matches, %.0f%% of the visible length explained, runner-up at %.0f%%",
                            best.matches, 100 * explained, 100 * ratio);
  }
  result.time_ms = MsSince(t0);
  return result;
}

}  // namespace ulysse
