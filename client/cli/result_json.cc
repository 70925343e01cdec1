#include "client/cli/result_json.h"

#include <cmath>

namespace ulysse::cli {
namespace {
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json AttitudeJson(const Attitude& a) {
  return {{"rx_deg", a.rx_deg}, {"ry_deg", a.ry_deg}, {"rz_deg", a.rz_deg},
          {"tx", a.tx},         {"ty", a.ty},         {"tz", a.tz}};
}

nlohmann::json TumJson(const Rigid3& world_from_cam) {
  const auto& q = world_from_cam.rotation;
  const auto& t = world_from_cam.translation;
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

nlohmann::json IntegrityJson(const StepResult& r) {
  const IntegrityFigures& f = r.integrity;
  nlohmann::json j = {{"fused", f.fused},
                      {"from_odometry", f.from_odometry},
                      {"innovation_sigma", Number(f.innovation_sigma)},
                      {"innovation_gate", Number(f.innovation_gate)},
                      {"position_sigma_m", Number(f.position_sigma_m)},
                      {"rotation_sigma_deg", Number(f.rotation_sigma_deg)},
                      {"image_position_sigma_m", Number(f.image_position_sigma_m)},
                      {"image_rotation_sigma_deg", Number(f.image_rotation_sigma_deg)},
                      {"coverage", Number(f.coverage)},
                      {"spread", Number(f.spread)},
                      {"support_px", Number(f.support_px)},
                      {"rival_ratio", Number(f.rival_ratio)},
                      {"rival_distance_m", Number(f.rival_distance_m)},
                      {"rival_angle_deg", Number(f.rival_angle_deg)},
                      {"rival_excluded", f.rival_excluded},
                      {"rivals_checked", f.rivals_checked},
                      {"odometry_scale", Number(f.odometry_scale)},
                      {"odometry_rotation_scale", Number(f.odometry_rotation_scale)},
                      {"confirming", f.confirming},
                      {"twin_matches", f.twin_matches},
                      {"scale_search_starts", f.scale_search_starts},
                      {"twin_shift_m", Number(f.twin_shift_m)},
                      {"twin_shift_deg", Number(f.twin_shift_deg)},
                      {"leave_out_shift_m", Number(f.leave_out_shift_m)},
                      {"leave_out_shift_deg", Number(f.leave_out_shift_deg)}};
  if (r.has_last_trusted) {
    j["last_trusted"] = {{"world_from_cam", TumJson(r.last_trusted_world_from_cam)},
                         {"age_frames", r.last_trusted_age_frames},
                         {"age_s", Number(r.last_trusted_age_s)}};
  }
  return j;
}

nlohmann::json RelocalizeJson(const RelocalizeResult& r) {
  nlohmann::json hypotheses = nlohmann::json::array();
  for (const PoseHypothesis& h : r.hypotheses) {
    hypotheses.push_back({{"world_from_cam", TumJson(h.world_from_cam)},
                          {"score", h.score},
                          {"support_px", h.support_px},
                          {"matches", h.matches},
                          {"mean_error_px", h.mean_error_px},
                          {"coverage", h.coverage},
                          {"visible_length_px", h.visible_length_px}});
  }
  return {{"status", ToString(r.status)},
          {"reason", r.reason},
          {"only_imprecise", r.only_imprecise},
          {"runner_up_ratio", r.runner_up_ratio},
          {"symmetric_ratio", r.symmetric_ratio},
          {"separation",
           {{"twin_matches", r.separation.twin_matches},
            {"twin_shift_m", Number(r.separation.twin_shift_m)},
            {"twin_shift_deg", Number(r.separation.twin_shift_deg)},
            {"leave_out_shift_m", Number(r.separation.leave_out_shift_m)},
            {"leave_out_shift_deg", Number(r.separation.leave_out_shift_deg)},
            {"pair_out_shift_m", Number(r.separation.pair_out_shift_m)},
            {"pair_out_shift_deg", Number(r.separation.pair_out_shift_deg)}}},
          {"world_from_cam", TumJson(r.world_from_cam)},
          {"time_ms", r.time_ms},
          {"segments", r.segments},
          {"vertical_segments", r.vertical_segments},
          {"hypotheses", hypotheses}};
}

}  // namespace ulysse::cli
