#include "server/convert.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>

#include "core/base/error.h"

namespace ulysse::server {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool Fail(std::string* error, const std::string& field, const std::string& message) {
  if (error) *error = field + ": " + message;
  return false;
}

bool Finite(double v, const std::string& field, std::string* error) {
  if (std::isfinite(v)) return true;
  return Fail(error, field, "must be a finite number, got " + Num(v));
}

}  // namespace

bool ValidateId(const std::string& id, const std::string& field, std::string* error) {
  if (id.empty()) return Fail(error, field, "is required");
  if (id.size() > 64) return Fail(error, field, "longer than 64 characters");
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return Fail(error, field, "may only hold letters, digits, '.', '_' and '-'");
  }
  return true;
}

bool ToVector3(const v1::Vec3& v, const std::string& field, Vector3* out, std::string* error) {
  if (!Finite(v.x(), field + ".x", error) || !Finite(v.y(), field + ".y", error) ||
      !Finite(v.z(), field + ".z", error)) {
    return false;
  }
  *out = Vector3(v.x(), v.y(), v.z());
  return true;
}

bool ToRigid3(const v1::Pose& pose, const std::string& field, Rigid3* out, std::string* error) {
  const v1::Quaternion& q = pose.rotation();
  for (auto [v, name] : {std::pair{q.x(), "x"}, {q.y(), "y"}, {q.z(), "z"}, {q.w(), "w"}}) {
    if (!Finite(v, field + ".rotation." + name, error)) return false;
  }
  const double norm = std::sqrt(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w());
  if (!(norm > 1e-9)) {
    return Fail(error, field + ".rotation", "quaternion must not be zero (x y z w; identity is 0 0 0 1)");
  }
  Vector3 t;
  if (!ToVector3(pose.translation(), field + ".translation", &t, error)) return false;
  *out = Rigid3(Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()), t);
  return true;
}

void FromRigid3(const Rigid3& pose, v1::Pose* out) {
  auto* q = out->mutable_rotation();
  q->set_x(pose.rotation.x());
  q->set_y(pose.rotation.y());
  q->set_z(pose.rotation.z());
  q->set_w(pose.rotation.w());
  auto* t = out->mutable_translation();
  t->set_x(pose.translation.x());
  t->set_y(pose.translation.y());
  t->set_z(pose.translation.z());
}

bool ToCamera(const v1::Camera& c, const std::string& field, Camera* out, std::string* error) {
  Camera camera;
  camera.width = c.width();
  camera.height = c.height();
  for (auto [v, name] : {std::pair{c.fx(), "fx"}, {c.fy(), "fy"}, {c.cx(), "cx"}, {c.cy(), "cy"}}) {
    if (!Finite(v, field + "." + name, error)) return false;
  }
  camera.fx = c.fx();
  camera.fy = c.fy();
  camera.cx = c.cx();
  camera.cy = c.cy();
  if (c.distortion_size() != 0 && c.distortion_size() != 5) {
    return Fail(error, field + ".distortion",
                "needs 0 or 5 values (k1 k2 p1 p2 k3), got " + std::to_string(c.distortion_size()));
  }
  for (int i = 0; i < c.distortion_size(); ++i) {
    if (!Finite(c.distortion(i), field + ".distortion[" + std::to_string(i) + "]", error)) return false;
    camera.distortion[i] = c.distortion(i);
  }
  if (auto problem = camera.Validate()) return Fail(error, field, *problem);
  *out = camera;
  return true;
}

void FromCamera(const Camera& camera, v1::Camera* out) {
  out->set_width(camera.width);
  out->set_height(camera.height);
  out->set_fx(camera.fx);
  out->set_fy(camera.fy);
  out->set_cx(camera.cx);
  out->set_cy(camera.cy);
  out->clear_distortion();
  if (camera.HasDistortion()) {
    for (double d : camera.distortion) out->add_distortion(d);
  }
}

bool ToMotion(const v1::Motion& m, const std::string& field, MotionSpec* out, std::string* error) {
  MotionSpec spec;
  switch (m.model()) {
    case v1::MOTION_MODEL_UNSPECIFIED:
    case v1::MOTION_MODEL_PLANAR: spec.model = MotionModel::kPlanar; break;
    case v1::MOTION_MODEL_FREE: spec.model = MotionModel::kFree; break;
    default: return Fail(error, field + ".model", "unknown motion model " + std::to_string(m.model()));
  }
  if (m.has_up()) {
    Vector3 up;
    if (!ToVector3(m.up(), field + ".up", &up, error)) return false;
    if (!(up.norm() > 1e-9)) return Fail(error, field + ".up", "must not be the zero vector");
    spec.up = up.normalized();
  }
  if (m.has_robot_from_cam() &&
      !ToRigid3(m.robot_from_cam(), field + ".robot_from_cam", &spec.robot_from_cam, error)) {
    return false;
  }
  *out = spec;
  return true;
}

bool ToCorrespondences(const v1::Correspondences& c, const std::string& field,
                       std::vector<Correspondence>* out, std::string* error) {
  if (c.items_size() < 3) {
    return Fail(error, field, "needs at least 3 correspondences, got " + std::to_string(c.items_size()));
  }
  std::vector<Correspondence> result;
  for (int i = 0; i < c.items_size(); ++i) {
    const auto& item = c.items(i);
    const std::string f = field + ".items[" + std::to_string(i) + "]";
    if (item.point_i() < 0 || item.point_j() < 0) return Fail(error, f, "point indices must be >= 0");
    if (item.point_i() == item.point_j()) return Fail(error, f, "point_i and point_j must differ");
    for (auto [v, name] : {std::pair{item.s1().x(), "s1.x"}, {item.s1().y(), "s1.y"},
                           {item.s2().x(), "s2.x"}, {item.s2().y(), "s2.y"}}) {
      if (!Finite(v, f + "." + name, error)) return false;
    }
    Correspondence r;
    r.point_i = item.point_i();
    r.point_j = item.point_j();
    r.s1 = Vector2(item.s1().x(), item.s1().y());
    r.s2 = Vector2(item.s2().x(), item.s2().y());
    if ((r.s1 - r.s2).norm() < 1e-6) return Fail(error, f, "segment endpoints s1 and s2 coincide");
    result.push_back(r);
  }
  *out = std::move(result);
  return true;
}

void FromCorrespondences(const std::vector<Correspondence>& c, v1::Correspondences* out) {
  out->clear_items();
  for (const Correspondence& r : c) {
    auto* item = out->add_items();
    item->set_point_i(r.point_i);
    item->set_point_j(r.point_j);
    item->mutable_s1()->set_x(r.s1.x());
    item->mutable_s1()->set_y(r.s1.y());
    item->mutable_s2()->set_x(r.s2.x());
    item->mutable_s2()->set_y(r.s2.y());
  }
}

bool ToOdometry(const v1::Frame& frame, Odometry* out, std::string* error) {
  *out = Odometry::None();
  if (!frame.has_odometry()) return true;
  Rigid3 pose;
  switch (frame.odometry().motion_case()) {
    case v1::Odometry::kAbsolute:
      if (!ToRigid3(frame.odometry().absolute(), "frame.odometry.absolute", &pose, error)) return false;
      *out = Odometry::Absolute(pose);
      return true;
    case v1::Odometry::kRelative:
      if (!ToRigid3(frame.odometry().relative(), "frame.odometry.relative", &pose, error)) return false;
      *out = Odometry::Relative(pose);
      return true;
    case v1::Odometry::MOTION_NOT_SET: return true;
  }
  return true;
}

bool ToTrackerConfig(const std::string& yaml, const std::string& field, TrackerConfig* out,
                     std::string* error) {
  TrackerConfig config;
  // A server never relocalizes on a frame worker: it runs them in the
  // background (server/relocalization_queue.h) unless the session says
  // "inline" or "off".
  config.relocalization.mode = "deferred";
  if (!yaml.empty()) {
    try {
      const YAML::Node node = YAML::Load(yaml);
      if (node.IsDefined() && !node.IsNull()) {
        if (!node.IsMap()) return Fail(error, field, "must be a YAML mapping of tracker config keys");
        ApplyTrackerConfig(node, field, &config);
      }
    } catch (const YAML::Exception& e) {
      return Fail(error, field, std::string("is not valid YAML: ") + e.what());
    } catch (const std::exception& e) {
      // ApplyTrackerConfig's message already starts with `field`.
      if (error) *error = e.what();
      return false;
    }
  }
  *out = config;
  return true;
}

v1::TrackStatus FromTrackStatus(TrackStatus status) {
  switch (status) {
    case TrackStatus::kOk: return v1::TRACK_STATUS_OK;
    case TrackStatus::kDegraded: return v1::TRACK_STATUS_DEGRADED;
    case TrackStatus::kLost: return v1::TRACK_STATUS_LOST;
  }
  return v1::TRACK_STATUS_UNSPECIFIED;
}

TrackStatus ToTrackStatus(v1::TrackStatus status) {
  switch (status) {
    case v1::TRACK_STATUS_OK: return TrackStatus::kOk;
    case v1::TRACK_STATUS_DEGRADED: return TrackStatus::kDegraded;
    default: return TrackStatus::kLost;
  }
}

void FromStepResult(const StepResult& r, v1::Localization* out) {
  out->set_status(FromTrackStatus(r.status));
  out->set_reason(r.reason);
  FromRigid3(r.world_from_cam, out->mutable_world_from_cam());
  auto* a = out->mutable_attitude();
  a->set_rx_deg(r.attitude.rx_deg);
  a->set_ry_deg(r.attitude.ry_deg);
  a->set_rz_deg(r.attitude.rz_deg);
  a->set_tx(r.attitude.tx);
  a->set_ty(r.attitude.ty);
  a->set_tz(r.attitude.tz);
  out->clear_covariance();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) out->add_covariance(r.covariance(i, j));
  }
  out->clear_matched();
  for (const MatchedEdge& m : r.matched) {
    auto* e = out->add_matched();
    e->set_edge_id(m.edge_id);
    e->set_point_i(m.point_i);
    e->set_point_j(m.point_j);
    e->mutable_s1()->set_x(m.segment.p1.x());
    e->mutable_s1()->set_y(m.segment.p1.y());
    e->mutable_s2()->set_x(m.segment.p2.x());
    e->mutable_s2()->set_y(m.segment.p2.y());
    e->set_residual_px(m.residual_px);
    e->set_gradient_angle(m.segment.gradient_angle);
    e->set_gradient_magnitude(m.segment.gradient_magnitude);
  }
  out->set_mean_error_px(r.mean_error_px);
  auto* c = out->mutable_counts();
  c->set_segments(r.segments);
  c->set_visible_edges(r.visible_edges);
  c->set_matched_edges(static_cast<int>(r.matched.size()));
  c->set_m3_candidates(r.m3_candidates);
  c->set_m3_triplets(r.m3_triplets);
  c->set_m3_solutions(r.m3_solutions);
  c->set_accumulator_peak(r.accumulator_peak);
  c->set_m4_rounds(r.m4_rounds);
  auto* t = out->mutable_times();
  t->set_detect_ms(r.times.detect_ms);
  t->set_m3_ms(r.times.m3_ms);
  t->set_m4_ms(r.times.m4_ms);
  t->set_track_ms(r.times.total_ms);
  t->set_integrity_ms(r.times.integrity_ms);
  t->set_relocalize_ms(r.times.relocalize_ms);
  out->set_path(r.path);
  const IntegrityFigures& f = r.integrity;
  auto* g = out->mutable_integrity();
  g->set_fused(f.fused);
  g->set_from_odometry(f.from_odometry);
  if (std::isfinite(f.innovation_sigma)) g->set_innovation_sigma(f.innovation_sigma);
  if (std::isfinite(f.innovation_gate)) g->set_innovation_gate(f.innovation_gate);
  if (std::isfinite(f.position_sigma_m)) g->set_position_sigma_m(f.position_sigma_m);
  if (std::isfinite(f.rotation_sigma_deg)) g->set_rotation_sigma_deg(f.rotation_sigma_deg);
  if (std::isfinite(f.image_position_sigma_m)) g->set_image_position_sigma_m(f.image_position_sigma_m);
  if (std::isfinite(f.image_rotation_sigma_deg)) g->set_image_rotation_sigma_deg(f.image_rotation_sigma_deg);
  if (std::isfinite(f.coverage)) g->set_coverage(f.coverage);
  if (std::isfinite(f.spread)) g->set_spread(f.spread);
  if (std::isfinite(f.support_px)) g->set_support_px(f.support_px);
  if (std::isfinite(f.rival_ratio)) g->set_rival_ratio(f.rival_ratio);
  if (std::isfinite(f.rival_distance_m)) g->set_rival_distance_m(f.rival_distance_m);
  if (std::isfinite(f.rival_angle_deg)) g->set_rival_angle_deg(f.rival_angle_deg);
  g->set_rival_excluded(f.rival_excluded);
  g->set_rivals_checked(f.rivals_checked);
  if (std::isfinite(f.odometry_scale)) g->set_odometry_scale(f.odometry_scale);
  if (std::isfinite(f.odometry_rotation_scale)) g->set_odometry_rotation_scale(f.odometry_rotation_scale);
  g->set_confirming(f.confirming);
  g->set_twin_matches(f.twin_matches);
  g->set_scale_search_starts(f.scale_search_starts);
  if (std::isfinite(f.twin_shift_m)) g->set_twin_shift_m(f.twin_shift_m);
  if (std::isfinite(f.twin_shift_deg)) g->set_twin_shift_deg(f.twin_shift_deg);
  if (std::isfinite(f.leave_out_shift_m)) g->set_leave_out_shift_m(f.leave_out_shift_m);
  if (std::isfinite(f.leave_out_shift_deg)) g->set_leave_out_shift_deg(f.leave_out_shift_deg);
  out->clear_last_trusted_world_from_cam();
  if (r.has_last_trusted) {
    FromRigid3(r.last_trusted_world_from_cam, out->mutable_last_trusted_world_from_cam());
    out->set_last_trusted_age_frames(r.last_trusted_age_frames);
    out->set_last_trusted_age_s(r.last_trusted_age_s);
  }
  out->set_localizing(r.wants_relocalization);
  out->clear_relocalization();
  if (r.relocalization) FromRelocalizeResult(*r.relocalization, out->mutable_relocalization());
}

IntegrityFigures ToIntegrityFigures(const v1::Integrity& g) {
  IntegrityFigures f;
  f.fused = g.fused();
  f.from_odometry = g.from_odometry();
  f.rival_excluded = g.rival_excluded();
  f.rivals_checked = g.rivals_checked();
  f.confirming = g.confirming();
  f.twin_matches = g.twin_matches();
  f.scale_search_starts = g.scale_search_starts();
  if (g.has_twin_shift_m()) f.twin_shift_m = g.twin_shift_m();
  if (g.has_twin_shift_deg()) f.twin_shift_deg = g.twin_shift_deg();
  if (g.has_leave_out_shift_m()) f.leave_out_shift_m = g.leave_out_shift_m();
  if (g.has_leave_out_shift_deg()) f.leave_out_shift_deg = g.leave_out_shift_deg();
  if (g.has_innovation_sigma()) f.innovation_sigma = g.innovation_sigma();
  if (g.has_innovation_gate()) f.innovation_gate = g.innovation_gate();
  if (g.has_position_sigma_m()) f.position_sigma_m = g.position_sigma_m();
  if (g.has_rotation_sigma_deg()) f.rotation_sigma_deg = g.rotation_sigma_deg();
  if (g.has_image_position_sigma_m()) f.image_position_sigma_m = g.image_position_sigma_m();
  if (g.has_image_rotation_sigma_deg()) f.image_rotation_sigma_deg = g.image_rotation_sigma_deg();
  if (g.has_coverage()) f.coverage = g.coverage();
  if (g.has_spread()) f.spread = g.spread();
  if (g.has_support_px()) f.support_px = g.support_px();
  if (g.has_rival_ratio()) f.rival_ratio = g.rival_ratio();
  if (g.has_rival_distance_m()) f.rival_distance_m = g.rival_distance_m();
  if (g.has_rival_angle_deg()) f.rival_angle_deg = g.rival_angle_deg();
  if (g.has_odometry_scale()) f.odometry_scale = g.odometry_scale();
  if (g.has_odometry_rotation_scale()) f.odometry_rotation_scale = g.odometry_rotation_scale();
  return f;
}

void FromRelocalizeResult(const RelocalizeResult& r, v1::Relocalization* out) {
  switch (r.status) {
    case RelocalizeStatus::kOk: out->set_status(v1::RELOCALIZATION_STATUS_OK); break;
    case RelocalizeStatus::kAmbiguous: out->set_status(v1::RELOCALIZATION_STATUS_AMBIGUOUS); break;
    case RelocalizeStatus::kFailed: out->set_status(v1::RELOCALIZATION_STATUS_FAILED); break;
  }
  out->set_reason(r.reason);
  out->set_time_ms(r.time_ms);
  out->clear_hypotheses();
  for (const PoseHypothesis& h : r.hypotheses) {
    auto* p = out->add_hypotheses();
    FromRigid3(h.world_from_cam, p->mutable_world_from_cam());
    p->set_score(h.support_px);
    p->set_matches(h.matches);
    p->set_mean_error_px(h.mean_error_px);
    p->set_coverage(h.coverage);
  }
}

void FromLocalizerState(const LocalizerState& s, internal::LocalizerState* out) {
  out->Clear();
  out->set_initialized(s.initialized);
  FromRigid3(s.world_from_cam, out->mutable_world_from_cam());
  out->set_status(FromTrackStatus(s.status));
  for (const MatchedEdge& m : s.matched) {
    auto* e = out->add_matched();
    e->set_edge_id(m.edge_id);
    e->set_point_i(m.point_i);
    e->set_point_j(m.point_j);
    e->mutable_p1()->set_x(m.segment.p1.x());
    e->mutable_p1()->set_y(m.segment.p1.y());
    e->mutable_p2()->set_x(m.segment.p2.x());
    e->mutable_p2()->set_y(m.segment.p2.y());
    e->set_gradient_angle(m.segment.gradient_angle);
    e->set_gradient_magnitude(m.segment.gradient_magnitude);
    e->set_residual_px(m.residual_px);
    e->set_polarity_doubtful(m.polarity_doubtful);
  }
  if (s.last_odom_from_robot) FromRigid3(*s.last_odom_from_robot, out->mutable_last_odom_from_robot());
  FromRigid3(s.last_motion, out->mutable_last_motion());
  out->set_consecutive_lost(s.consecutive_lost);
  out->set_coasted_frames(s.coasted_frames);
  out->set_weakly_refused(s.weakly_refused);
  out->set_steps(s.steps);
  out->set_reset_pending(s.reset_pending);
  auto* f = out->mutable_filter();
  f->set_valid(s.filter.valid);
  FromRigid3(s.filter.world_from_cam, f->mutable_world_from_cam());
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) f->add_covariance(s.filter.covariance(i, j));
  }
  f->set_translation_information(s.filter.translation_information);
  f->set_translation_sum(s.filter.translation_sum);
  f->set_rotation_information(s.filter.rotation_information);
  f->set_rotation_sum(s.filter.rotation_sum);
  f->set_steps_since_fused(s.filter.steps_since_fused);
  f->set_distance_since_fused_m(s.filter.distance_since_fused_m);
  out->set_previous_fused(s.previous_fused);
  out->set_previous_passed(s.previous_passed);
  out->set_separation_doubt(s.separation_doubt);
  if (std::isfinite(s.prediction_error_px)) out->set_prediction_error_px(s.prediction_error_px);
  if (s.has_trusted) FromRigid3(s.last_trusted, out->mutable_last_trusted());
  out->set_last_trusted_step(s.last_trusted_step);
  out->set_last_trusted_time(s.last_trusted_time);
  out->set_consecutive_unfused(s.consecutive_unfused);
  out->set_unfused_doubtful(s.unfused_doubtful);
  out->set_confirm_remaining(s.confirm_remaining);
  out->set_unverified_remaining(s.unverified_remaining);
  out->set_doubted_remaining(s.doubted_remaining);
  out->set_relocalized_doubted_remaining(s.relocalized_doubted_remaining);
  out->set_global_pending(s.global_pending);
  for (const StepMotion& m : s.recent_motions) {
    auto* r = out->add_recent_motions();
    r->set_step(m.step);
    if (m.has_odometry) FromRigid3(m.prev_robot_from_robot, r->mutable_prev_robot_from_robot());
  }
  for (const PoseCandidate& c : s.candidates) {
    auto* p = out->add_candidates();
    FromRigid3(c.world_from_cam, p->mutable_world_from_cam());
    p->set_log_evidence(c.log_evidence);
    p->set_frames(c.frames);
    p->set_misses(c.misses);
    p->set_leads(c.leads);
    p->set_translation_scale(c.translation_scale);
    p->set_rotation_scale(c.rotation_scale);
  }
  out->set_candidates_complete(s.candidates_complete);
}

bool ToLocalizerState(const internal::LocalizerState& s, LocalizerState* out, std::string* error) {
  LocalizerState state;
  state.initialized = s.initialized();
  if (!ToRigid3(s.world_from_cam(), "state.world_from_cam", &state.world_from_cam, error)) return false;
  state.status = ToTrackStatus(s.status());
  for (int i = 0; i < s.matched_size(); ++i) {
    const auto& e = s.matched(i);
    MatchedEdge m;
    m.edge_id = e.edge_id();
    m.point_i = e.point_i();
    m.point_j = e.point_j();
    m.segment.p1 = Vector2(e.p1().x(), e.p1().y());
    m.segment.p2 = Vector2(e.p2().x(), e.p2().y());
    UpdateGeometry(&m.segment);
    m.segment.gradient_angle = e.gradient_angle();
    m.segment.gradient_magnitude = e.gradient_magnitude();
    m.residual_px = e.residual_px();
    m.polarity_doubtful = e.polarity_doubtful();
    state.matched.push_back(m);
  }
  if (s.has_last_odom_from_robot()) {
    Rigid3 odom;
    if (!ToRigid3(s.last_odom_from_robot(), "state.last_odom_from_robot", &odom, error)) return false;
    state.last_odom_from_robot = odom;
  }
  if (!ToRigid3(s.last_motion(), "state.last_motion", &state.last_motion, error)) return false;
  state.consecutive_lost = s.consecutive_lost();
  state.coasted_frames = s.coasted_frames();
  state.weakly_refused = s.weakly_refused();
  state.steps = s.steps();
  state.reset_pending = s.reset_pending();
  // A state written before the integrity fields has no filter: it starts
  // from the last pose, as after a reset.
  if (s.has_filter()) {
    const auto& f = s.filter();
    if (f.covariance_size() != 36) {
      *error = "state.filter.covariance has " + std::to_string(f.covariance_size()) + " values, expected 36";
      return false;
    }
    state.filter.valid = f.valid();
    if (!ToRigid3(f.world_from_cam(), "state.filter.world_from_cam", &state.filter.world_from_cam, error)) return false;
    for (int i = 0; i < 36; ++i) state.filter.covariance(i / 6, i % 6) = f.covariance(i);
    state.filter.translation_information = f.translation_information();
    state.filter.translation_sum = f.translation_sum();
    state.filter.rotation_information = f.rotation_information();
    state.filter.rotation_sum = f.rotation_sum();
    state.filter.steps_since_fused = f.steps_since_fused();
    state.filter.distance_since_fused_m = f.distance_since_fused_m();
    if (!state.filter.covariance.allFinite() || !(state.filter.translation_information > 0) ||
        !(state.filter.rotation_information > 0)) {
      *error = "state.filter is not finite";
      return false;
    }
  }
  state.previous_fused = s.previous_fused();
  state.previous_passed = s.previous_passed();
  state.separation_doubt = s.separation_doubt();
  if (s.has_prediction_error_px()) {
    if (!(std::isfinite(s.prediction_error_px()) && s.prediction_error_px() >= 0)) {
      *error = "state.prediction_error_px must be finite and >= 0";
      return false;
    }
    state.prediction_error_px = s.prediction_error_px();
  }
  if (s.has_last_trusted()) {
    if (!ToRigid3(s.last_trusted(), "state.last_trusted", &state.last_trusted, error)) return false;
    state.has_trusted = true;
  }
  state.last_trusted_step = s.last_trusted_step();
  state.last_trusted_time = s.last_trusted_time();
  state.consecutive_unfused = s.consecutive_unfused();
  state.unfused_doubtful = s.unfused_doubtful();
  state.confirm_remaining = s.confirm_remaining();
  state.unverified_remaining = s.unverified_remaining();
  state.doubted_remaining = s.doubted_remaining();
  state.relocalized_doubted_remaining = s.relocalized_doubted_remaining();
  state.global_pending = s.global_pending();
  for (const auto& m : s.recent_motions()) {
    StepMotion sm;
    sm.step = m.step();
    sm.has_odometry = m.has_prev_robot_from_robot();
    if (sm.has_odometry && !ToRigid3(m.prev_robot_from_robot(), "state.recent_motions", &sm.prev_robot_from_robot,
                                     error)) {
      return false;
    }
    state.recent_motions.push_back(sm);
  }
  for (const auto& c : s.candidates()) {
    PoseCandidate pc;
    if (!ToRigid3(c.world_from_cam(), "state.candidates.world_from_cam", &pc.world_from_cam, error)) return false;
    pc.log_evidence = c.log_evidence();
    pc.frames = c.frames();
    pc.misses = c.misses();
    pc.leads = c.leads();
    // Not finite, or out of any odometry's range: none yet (learnt again).
    auto scale = [](double k) { return std::isfinite(k) && k > 0 && k < 100 ? k : 0.0; };
    pc.translation_scale = scale(c.translation_scale());
    pc.rotation_scale = scale(c.rotation_scale());
    state.candidates.push_back(pc);
  }
  state.candidates_complete = s.candidates_complete();
  *out = std::move(state);
  return true;
}

}  // namespace ulysse::server
