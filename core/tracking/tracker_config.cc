#include "core/tracking/tracker_config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <vector>

#include "core/base/error.h"
#include "core/io/yaml_util.h"

namespace ulysse {
namespace {

// One leaf key of the config: its dotted path, a reader and a writer. The
// list below is the single source of the YAML schema, so that loading,
// unknown-key checks and --print-config never disagree.
struct Field {
  std::string key;
  std::function<void(const std::string& file, const YAML::Node& node, TrackerConfig* c)> read;
  std::function<std::string(const TrackerConfig& c)> write;
};

using io::FormatDouble;

// Helpers building fields from member accessors.
Field Dbl(std::string key, std::function<double&(TrackerConfig&)> get, double min_value,
          bool strict_min) {
  Field f;
  f.key = key;
  f.read = [key, get, min_value, strict_min](const std::string& file, const YAML::Node& node,
                                             TrackerConfig* c) {
    const double v = io::ReadDouble(file, node, key);
    if (!std::isfinite(v) || (strict_min ? v <= min_value : v < min_value)) {
      throw io::ErrorAtNode(file, node,
                            "'" + key + "' must be " + (strict_min ? "> " : ">= ") +
                                FormatDouble(min_value) + ", got '" + node.Scalar() + "'");
    }
    get(*c) = v;
  };
  f.write = [get](const TrackerConfig& c) {
    return FormatDouble(get(const_cast<TrackerConfig&>(c)));
  };
  return f;
}

Field Int(std::string key, std::function<int&(TrackerConfig&)> get, int min_value) {
  Field f;
  f.key = key;
  f.read = [key, get, min_value](const std::string& file, const YAML::Node& node,
                                 TrackerConfig* c) {
    const int v = io::ReadInt(file, node, key);
    if (v < min_value) {
      throw io::ErrorAtNode(file, node,
                            "'" + key + "' must be >= " + std::to_string(min_value) + ", got " +
                                std::to_string(v));
    }
    get(*c) = v;
  };
  f.write = [get](const TrackerConfig& c) {
    return std::to_string(get(const_cast<TrackerConfig&>(c)));
  };
  return f;
}

Field Bool(std::string key, std::function<bool&(TrackerConfig&)> get) {
  Field f;
  f.key = key;
  f.read = [key, get](const std::string& file, const YAML::Node& node, TrackerConfig* c) {
    const std::string s = io::ReadString(file, node, key);
    if (s == "true" || s == "yes" || s == "on") {
      get(*c) = true;
    } else if (s == "false" || s == "no" || s == "off") {
      get(*c) = false;
    } else {
      throw io::ErrorAtNode(file, node, "'" + key + "' must be true or false, got '" + s + "'");
    }
  };
  f.write = [get](const TrackerConfig& c) {
    return std::string(get(const_cast<TrackerConfig&>(c)) ? "true" : "false");
  };
  return f;
}

Field Str(std::string key, std::function<std::string&(TrackerConfig&)> get,
          std::vector<std::string> allowed) {
  Field f;
  f.key = key;
  f.read = [key, get, allowed](const std::string& file, const YAML::Node& node,
                               TrackerConfig* c) {
    const std::string s = io::ReadString(file, node, key);
    if (!allowed.empty()) {
      bool ok = false;
      std::string list;
      for (const auto& a : allowed) {
        ok = ok || a == s;
        list += (list.empty() ? "" : ", ") + a;
      }
      if (!ok) {
        throw io::ErrorAtNode(file, node,
                              "'" + key + "' must be one of " + list + ", got '" + s + "'");
      }
    }
    get(*c) = s;
  };
  f.write = [get](const TrackerConfig& c) { return get(const_cast<TrackerConfig&>(c)); };
  return f;
}

template <class E>
Field Enum(std::string key, std::function<E&(TrackerConfig&)> get,
           std::vector<std::pair<std::string, E>> names) {
  Field f;
  f.key = key;
  f.read = [key, get, names](const std::string& file, const YAML::Node& node, TrackerConfig* c) {
    const std::string s = io::ReadString(file, node, key);
    std::string list;
    for (const auto& [name, value] : names) {
      if (name == s) {
        get(*c) = value;
        return;
      }
      list += (list.empty() ? "" : ", ") + name;
    }
    throw io::ErrorAtNode(file, node, "'" + key + "' must be one of " + list + ", got '" + s + "'");
  };
  f.write = [get, names](const TrackerConfig& c) {
    const E v = get(const_cast<TrackerConfig&>(c));
    for (const auto& [name, value] : names) {
      if (value == v) return name;
    }
    return std::string("?");
  };
  return f;
}

#define ULYSSE_REF(type, expr) [](TrackerConfig& c) -> type& { return c.expr; }

const std::vector<Field>& Fields() {
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    // detector
    f.push_back(Str("detector.name", ULYSSE_REF(std::string, detector.name), {}));
    f.push_back(Dbl("detector.min_length_px", ULYSSE_REF(double, detector.min_length_px), 0, false));
    f.push_back(Str("detector.edge_operator", ULYSSE_REF(std::string, detector.edge_operator),
                    {"canny", "deriche"}));
    f.push_back(Dbl("detector.canny_low", ULYSSE_REF(double, detector.canny_low), 0, false));
    f.push_back(Dbl("detector.canny_high", ULYSSE_REF(double, detector.canny_high), 0, false));
    f.push_back(Dbl("detector.split_tolerance_px",
                    ULYSSE_REF(double, detector.split_tolerance_px), 0, true));
    // top level
    f.push_back(Enum<PredictionMode>("prediction", ULYSSE_REF(PredictionMode, prediction),
                                     {{"odometry", PredictionMode::kOdometry},
                                      {"constant_velocity", PredictionMode::kConstantVelocity},
                                      {"static", PredictionMode::kStatic}}));
    f.push_back(Str("strategy", ULYSSE_REF(std::string, strategy), {"prediction-first", "m3"}));
    // m3.match
    f.push_back(Dbl("m3.match.max_distance_px", ULYSSE_REF(double, m3.match.max_distance_px), 0, true));
    f.push_back(Dbl("m3.match.max_angle_deg", ULYSSE_REF(double, m3.match.max_angle_deg), 0, true));
    f.push_back(Dbl("m3.match.min_length_px", ULYSSE_REF(double, m3.match.min_length_px), 0, false));
    f.push_back(Dbl("m3.match.max_gradient_angle_deg",
                    ULYSSE_REF(double, m3.match.max_gradient_angle_deg), 0, true));
    f.push_back(Dbl("m3.match.max_gradient_magnitude_ratio",
                    ULYSSE_REF(double, m3.match.max_gradient_magnitude_ratio), 0, true));
    f.push_back(Int("m3.match.candidates_per_edge", ULYSSE_REF(int, m3.match.candidates_per_edge), 1));
    // m3.bounds
    f.push_back(Dbl("m3.bounds.rx_deg", ULYSSE_REF(double, m3.bounds.rx_deg), 0, true));
    f.push_back(Dbl("m3.bounds.ry_deg", ULYSSE_REF(double, m3.bounds.ry_deg), 0, true));
    f.push_back(Dbl("m3.bounds.rz_deg", ULYSSE_REF(double, m3.bounds.rz_deg), 0, true));
    f.push_back(Dbl("m3.bounds.tx_m", ULYSSE_REF(double, m3.bounds.tx_m), 0, true));
    f.push_back(Dbl("m3.bounds.ty_m", ULYSSE_REF(double, m3.bounds.ty_m), 0, true));
    f.push_back(Dbl("m3.bounds.tz_m", ULYSSE_REF(double, m3.bounds.tz_m), 0, true));
    f.push_back(Dbl("m3.free_bounds.rx_deg", ULYSSE_REF(double, m3.free_bounds.rx_deg), 0, true));
    f.push_back(Dbl("m3.free_bounds.ry_deg", ULYSSE_REF(double, m3.free_bounds.ry_deg), 0, true));
    f.push_back(Dbl("m3.free_bounds.rz_deg", ULYSSE_REF(double, m3.free_bounds.rz_deg), 0, true));
    f.push_back(Dbl("m3.free_bounds.tx_m", ULYSSE_REF(double, m3.free_bounds.tx_m), 0, true));
    f.push_back(Dbl("m3.free_bounds.ty_m", ULYSSE_REF(double, m3.free_bounds.ty_m), 0, true));
    f.push_back(Dbl("m3.free_bounds.tz_m", ULYSSE_REF(double, m3.free_bounds.tz_m), 0, true));
    // m3
    f.push_back(Dbl("m3.lost_bounds_scale", ULYSSE_REF(double, m3.lost_bounds_scale), 1, false));
    f.push_back(Int("m3.max_triplets", ULYSSE_REF(int, m3.max_triplets), 1));
    f.push_back(Int("m3.max_edges", ULYSSE_REF(int, m3.max_edges), 3));
    f.push_back(Dbl("m3.min_line_angle_deg", ULYSSE_REF(double, m3.min_line_angle_deg), 0, false));
    f.push_back(Dbl("m3.min_plane_triple_product",
                    ULYSSE_REF(double, m3.min_plane_triple_product), 0, false));
    f.push_back(Int("m3.early_stop_votes", ULYSSE_REF(int, m3.early_stop_votes), 1));
    f.push_back(Dbl("m3.early_stop_ratio", ULYSSE_REF(double, m3.early_stop_ratio), 1, false));
    f.push_back(Dbl("m3.bin_angle_deg", ULYSSE_REF(double, m3.bin_angle_deg), 0, true));
    f.push_back(Dbl("m3.bin_translation_m", ULYSSE_REF(double, m3.bin_translation_m), 0, true));
    f.push_back(Dbl("m3.bin_translation_depth_fraction",
                    ULYSSE_REF(double, m3.bin_translation_depth_fraction), 0, false));
    // m4
    f.push_back(Dbl("m4.max_distance_px", ULYSSE_REF(double, m4.max_distance_px), 0, true));
    f.push_back(Dbl("m4.max_angle_deg", ULYSSE_REF(double, m4.max_angle_deg), 0, true));
    f.push_back(Dbl("m4.min_length_px", ULYSSE_REF(double, m4.min_length_px), 0, false));
    f.push_back(Dbl("m4.min_overlap_fraction", ULYSSE_REF(double, m4.min_overlap_fraction), 0, false));
    f.push_back(Dbl("m4.coarse_distance_scale", ULYSSE_REF(double, m4.coarse_distance_scale), 1, false));
    f.push_back(Bool("m4.check_gradient", ULYSSE_REF(bool, m4.check_gradient)));
    f.push_back(Bool("m4.planar", ULYSSE_REF(bool, m4.planar)));
    f.push_back(Dbl("m4.reject_residual_px", ULYSSE_REF(double, m4.reject_residual_px), 0, false));
    f.push_back(Dbl("m4.reject_median_scale", ULYSSE_REF(double, m4.reject_median_scale), 1, false));
    f.push_back(Int("m4.iterations_per_round", ULYSSE_REF(int, m4.iterations_per_round), 1));
    f.push_back(Int("m4.max_rounds", ULYSSE_REF(int, m4.max_rounds), 1));
    f.push_back(Enum<RobustLoss>("m4.loss", ULYSSE_REF(RobustLoss, m4.loss),
                                 {{"none", RobustLoss::kNone},
                                  {"huber", RobustLoss::kHuber},
                                  {"cauchy", RobustLoss::kCauchy}}));
    f.push_back(Dbl("m4.loss_scale_px", ULYSSE_REF(double, m4.loss_scale_px), 0, true));
    // status
    f.push_back(Int("status.min_matches_ok", ULYSSE_REF(int, status.min_matches_ok), 0));
    f.push_back(Dbl("status.min_matched_fraction_ok",
                    ULYSSE_REF(double, status.min_matched_fraction_ok), 0, false));
    f.push_back(Int("status.min_matches_ok_small", ULYSSE_REF(int, status.min_matches_ok_small), 0));
    f.push_back(Dbl("status.max_error_ok_px", ULYSSE_REF(double, status.max_error_ok_px), 0, true));
    f.push_back(Int("status.min_matches_tracked", ULYSSE_REF(int, status.min_matches_tracked), 3));
    f.push_back(Dbl("status.max_error_tracked_px",
                    ULYSSE_REF(double, status.max_error_tracked_px), 0, true));
    // face_border
    f.push_back(Bool("face_border.enabled", ULYSSE_REF(bool, face_border.enabled)));
    f.push_back(Dbl("face_border.min_gap_px", ULYSSE_REF(double, face_border.min_gap_px), 0, false));
    f.push_back(Dbl("face_border.max_gap_px", ULYSSE_REF(double, face_border.max_gap_px), 0, true));
    f.push_back(Dbl("face_border.max_angle_deg", ULYSSE_REF(double, face_border.max_angle_deg), 0, true));
    f.push_back(Dbl("face_border.min_overlap_fraction", ULYSSE_REF(double, face_border.min_overlap_fraction), 0, false));
    f.push_back(Bool("face_border.refuse_bands", ULYSSE_REF(bool, face_border.refuse_bands)));
    f.push_back(Bool("face_border.spare_doubtful_matches", ULYSSE_REF(bool, face_border.spare_doubtful_matches)));
    f.push_back(Dbl("face_border.max_band_contrast_ratio", ULYSSE_REF(double, face_border.max_band_contrast_ratio), 1, false));
    // integrity
    f.push_back(Bool("integrity.enabled", ULYSSE_REF(bool, integrity.enabled)));
    f.push_back(Dbl("integrity.max_position_sigma_m", ULYSSE_REF(double, integrity.max_position_sigma_m), 0, true));
    f.push_back(Dbl("integrity.max_rotation_sigma_deg", ULYSSE_REF(double, integrity.max_rotation_sigma_deg), 0, true));
    f.push_back(Dbl("integrity.max_image_position_sigma_m", ULYSSE_REF(double, integrity.max_image_position_sigma_m), 0, true));
    f.push_back(Dbl("integrity.pixel_sigma_floor", ULYSSE_REF(double, integrity.pixel_sigma_floor), 0, true));
    f.push_back(Dbl("integrity.innovation_gate_z", ULYSSE_REF(double, integrity.innovation_gate_z), 0, true));
    f.push_back(Dbl("integrity.rival_ratio", ULYSSE_REF(double, integrity.rival_ratio), 0, true));
    f.push_back(Dbl("integrity.rival_min_distance_m", ULYSSE_REF(double, integrity.rival_min_distance_m), 0, true));
    f.push_back(Dbl("integrity.rival_min_angle_deg", ULYSSE_REF(double, integrity.rival_min_angle_deg), 0, true));
    f.push_back(Dbl("integrity.min_coverage_ok", ULYSSE_REF(double, integrity.min_coverage_ok), 0, false));
    f.push_back(Dbl("integrity.min_spread_ok", ULYSSE_REF(double, integrity.min_spread_ok), 0, false));
    f.push_back(Dbl("integrity.max_twin_shift_m", ULYSSE_REF(double, integrity.max_twin_shift_m), 0, false));
    f.push_back(Dbl("integrity.max_twin_shift_deg", ULYSSE_REF(double, integrity.max_twin_shift_deg), 0, true));
    f.push_back(Int("integrity.min_twin_free_matches", ULYSSE_REF(int, integrity.min_twin_free_matches), 3));
    f.push_back(Int("integrity.leave_out_longest", ULYSSE_REF(int, integrity.leave_out_longest), 0));
    f.push_back(Int("integrity.leave_out_strongest", ULYSSE_REF(int, integrity.leave_out_strongest), 0));
    f.push_back(Int("integrity.leave_out_pairs_among", ULYSSE_REF(int, integrity.leave_out_pairs_among), 0));
    f.push_back(Int("integrity.confirm_frames", ULYSSE_REF(int, integrity.confirm_frames), 0));
    f.push_back(Bool("integrity.confirm_after_separation", ULYSSE_REF(bool, integrity.confirm_after_separation)));
    f.push_back(Bool("integrity.odometry_prior", ULYSSE_REF(bool, integrity.odometry_prior)));
    f.push_back(Dbl("integrity.prior_pixel_sigma", ULYSSE_REF(double, integrity.prior_pixel_sigma), 0, true));
    f.push_back(Int("integrity.prior_noise_max_matches", ULYSSE_REF(int, integrity.prior_noise_max_matches), 0));
    f.push_back(Dbl("integrity.prior_max_pixel_sigma", ULYSSE_REF(double, integrity.prior_max_pixel_sigma), 0, true));
    f.push_back(Bool("integrity.m3_odometry_prior", ULYSSE_REF(bool, integrity.m3_odometry_prior)));
    f.push_back(Bool("integrity.report_weighed_weak_fit", ULYSSE_REF(bool, integrity.report_weighed_weak_fit)));
    f.push_back(Dbl("integrity.reset_position_sigma_m", ULYSSE_REF(double, integrity.reset_position_sigma_m), 0, true));
    f.push_back(Dbl("integrity.reset_rotation_sigma_deg", ULYSSE_REF(double, integrity.reset_rotation_sigma_deg), 0, true));
    // odometry error model
    f.push_back(Dbl("odometry.scale_min", ULYSSE_REF(double, odometry.scale_min), 0, true));
    f.push_back(Dbl("odometry.scale_max", ULYSSE_REF(double, odometry.scale_max), 0, true));
    f.push_back(Dbl("odometry.noise_m", ULYSSE_REF(double, odometry.noise_m), 0, false));
    f.push_back(Dbl("odometry.noise_per_m", ULYSSE_REF(double, odometry.noise_per_m), 0, false));
    f.push_back(Dbl("odometry.noise_deg", ULYSSE_REF(double, odometry.noise_deg), 0, false));
    f.push_back(Dbl("odometry.noise_deg_per_deg", ULYSSE_REF(double, odometry.noise_deg_per_deg), 0, false));
    f.push_back(Dbl("odometry.noise_deg_per_m", ULYSSE_REF(double, odometry.noise_deg_per_m), 0, false));
    f.push_back(Dbl("odometry.calibration_memory_steps", ULYSSE_REF(double, odometry.calibration_memory_steps), 1, false));
    f.push_back(Dbl("odometry.visual_step_noise_m", ULYSSE_REF(double, odometry.visual_step_noise_m), 0, true));
    f.push_back(Dbl("odometry.visual_step_noise_deg", ULYSSE_REF(double, odometry.visual_step_noise_deg), 0, true));
    f.push_back(Int("odometry.scale_search_steps", ULYSSE_REF(int, odometry.scale_search_steps), 1));
    // constant velocity
    f.push_back(Dbl("constant_velocity.position_fraction_of_depth",
                    ULYSSE_REF(double, constant_velocity.position_fraction_of_depth), 0, false));
    f.push_back(Dbl("constant_velocity.rotation_deg", ULYSSE_REF(double, constant_velocity.rotation_deg), 0, false));
    f.push_back(Dbl("constant_velocity.velocity_fraction",
                    ULYSSE_REF(double, constant_velocity.velocity_fraction), 0, false));
    // relocalization
    f.push_back(Str("relocalization.mode", ULYSSE_REF(std::string, relocalization.mode),
                    {"inline", "deferred", "off"}));
    f.push_back(Int("relocalization.after_lost_frames", ULYSSE_REF(int, relocalization.after_lost_frames), 1));
    f.push_back(Int("relocalization.after_unfused_frames",
                    ULYSSE_REF(int, relocalization.after_unfused_frames), 1));
    f.push_back(Dbl("relocalization.supporting_coverage",
                    ULYSSE_REF(double, relocalization.supporting_coverage), 0, false));
    f.push_back(Dbl("relocalization.precision_exponent",
                    ULYSSE_REF(double, relocalization.precision_exponent), 0, false));
    f.push_back(Dbl("relocalization.symmetric_ambiguity_ratio",
                    ULYSSE_REF(double, relocalization.symmetric_ambiguity_ratio), 0, true));
    f.push_back(Int("relocalization.candidate_lead_frames",
                    ULYSSE_REF(int, relocalization.candidate_lead_frames), 0));
    f.push_back(Bool("relocalization.adopt_fitting_only", ULYSSE_REF(bool, relocalization.adopt_fitting_only)));
    f.push_back(Int("relocalization.separation_pairs_among",
                    ULYSSE_REF(int, relocalization.separation_pairs_among), 0));
    // dead reckoning through views without enough model edges
    f.push_back(Int("coast.max_frames", ULYSSE_REF(int, coast.max_frames), 0));
    f.push_back(Int("coast.max_visible_edges", ULYSSE_REF(int, coast.max_visible_edges), 0));
    f.push_back(Dbl("coast.min_matched_fraction", ULYSSE_REF(double, coast.min_matched_fraction), 0, false));
    f.push_back(Dbl("coast.max_position_sigma_m", ULYSSE_REF(double, coast.max_position_sigma_m), 0, true));
    // detection bands
    f.push_back(Bool("bands.enabled", ULYSSE_REF(bool, bands.enabled)));
    f.push_back(Dbl("bands.sigma_scale", ULYSSE_REF(double, bands.sigma_scale), 0, false));
    f.push_back(Dbl("bands.min_half_width_px", ULYSSE_REF(double, bands.min_half_width_px), 0, false));
    f.push_back(Dbl("bands.observed_error_scale", ULYSSE_REF(double, bands.observed_error_scale), 0, false));
    f.push_back(Dbl("bands.max_coverage", ULYSSE_REF(double, bands.max_coverage), 0, true));
    f.push_back(Int("bands.tile_px", ULYSSE_REF(int, bands.tile_px), 4));
    return f;
  }();
  return fields;
}

#undef ULYSSE_REF

void ApplyMap(const YAML::Node& node, const std::string& prefix, const std::string& where,
              const std::map<std::string, const Field*>& by_key, TrackerConfig* config) {
  if (!node.IsMap()) {
    throw io::ErrorAtNode(where, node,
                          prefix.empty() ? std::string("tracker config must be a map")
                                         : "'" + prefix + "' must be a map");
  }
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    const auto it = by_key.find(path);
    if (it != by_key.end()) {
      it->second->read(where, kv.second, config);
      continue;
    }
    // A group ("m3", "m3.match", ...) when some field starts with path + ".".
    const auto group = by_key.lower_bound(path + ".");
    if (group != by_key.end() && group->first.rfind(path + ".", 0) == 0) {
      ApplyMap(kv.second, path, where, by_key, config);
      continue;
    }
    throw io::ErrorAtNode(where, kv.first, "unknown key '" + path + "' in tracker config");
  }
}

}  // namespace

void ApplyTrackerConfig(const YAML::Node& node, const std::string& where, TrackerConfig* config) {
  if (!node.IsDefined() || node.IsNull()) return;  // an empty file keeps the defaults
  std::map<std::string, const Field*> by_key;
  for (const Field& f : Fields()) by_key[f.key] = &f;
  TrackerConfig updated = *config;
  ApplyMap(node, "", where, by_key, &updated);
  if (updated.m4.loss_scale_px <= 0) throw Error(where + ": m4.loss_scale_px must be > 0");
  if (updated.status.max_error_tracked_px < updated.status.max_error_ok_px) {
    throw io::ErrorAtNode(where, node,
                          "status.max_error_tracked_px must be >= status.max_error_ok_px");
  }
  if (updated.status.min_matches_tracked > updated.status.min_matches_ok) {
    throw io::ErrorAtNode(where, node,
                          "status.min_matches_tracked must be <= status.min_matches_ok");
  }
  if (updated.odometry.scale_min > updated.odometry.scale_max) {
    throw io::ErrorAtNode(where, node, "odometry.scale_min must be <= odometry.scale_max");
  }
  *config = updated;
}

TrackerConfig LoadTrackerConfig(const std::filesystem::path& path) {
  const YAML::Node root = io::LoadYamlFile(path);
  TrackerConfig config;
  ApplyTrackerConfig(root, path.string(), &config);
  return config;
}

std::string TrackerConfigToYaml(const TrackerConfig& config) {
  // Fields are listed group by group, so a change of prefix opens a group.
  std::ostringstream out;
  out << "# ulysse tracker config (every key; values are the ones in force)\n";
  std::vector<std::string> open;  // the groups currently open
  for (const Field& f : Fields()) {
    std::vector<std::string> parts;
    std::string::size_type start = 0, dot;
    while ((dot = f.key.find('.', start)) != std::string::npos) {
      parts.push_back(f.key.substr(start, dot - start));
      start = dot + 1;
    }
    const std::string leaf = f.key.substr(start);
    size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    open.resize(common);
    for (size_t i = common; i < parts.size(); ++i) {
      out << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    out << std::string(2 * parts.size(), ' ') << leaf << ": " << f.write(config) << "\n";
  }
  return out.str();
}

}  // namespace ulysse
