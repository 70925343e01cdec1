#include "core/io/trajectory_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ulysse {
namespace {

ErrorStats Stats(std::vector<double> values) {
  ErrorStats s;
  if (values.empty()) return s;
  double sum = 0, sum_sq = 0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
    s.max = std::max(s.max, v);
  }
  const size_t n = values.size();
  s.mean = sum / n;
  s.rms = std::sqrt(sum_sq / n);
  std::sort(values.begin(), values.end());
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  return s;
}

}  // namespace

TrajectoryErrors CompareTrajectories(const std::vector<StampedPose>& estimate,
                                     const std::vector<StampedPose>& groundtruth, double max_t_m,
                                     double max_r_deg, double timestamp_tolerance) {
  TrajectoryErrors e;
  e.estimate_count = static_cast<int>(estimate.size());
  e.groundtruth_count = static_cast<int>(groundtruth.size());
  e.max_t_m = max_t_m;
  e.max_r_deg = max_r_deg;

  std::vector<int> order(groundtruth.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return groundtruth[a].timestamp < groundtruth[b].timestamp; });

  std::vector<double> t_errors, r_errors;
  for (const StampedPose& est : estimate) {
    // Nearest ground-truth timestamp: the first at or after, or the one before.
    const auto it = std::lower_bound(order.begin(), order.end(), est.timestamp, [&](int i, double t) {
      return groundtruth[i].timestamp < t;
    });
    int best = -1;
    double best_dt = std::numeric_limits<double>::infinity();
    for (auto c : {it, it == order.begin() ? order.end() : it - 1}) {
      if (c == order.end()) continue;
      const double dt = std::abs(groundtruth[*c].timestamp - est.timestamp);
      if (dt < best_dt) {
        best_dt = dt;
        best = *c;
      }
    }
    if (best < 0 || !(best_dt <= timestamp_tolerance)) continue;
    ++e.matched;
    const StampedPose& gt = groundtruth[best];
    FrameError f;
    f.timestamp = est.timestamp;
    f.groundtruth_timestamp = gt.timestamp;
    if (!est.pose.rotation.coeffs().allFinite() || !est.pose.translation.allFinite()) {
      ++e.non_finite;
      f.translation_m = f.rotation_deg = std::numeric_limits<double>::infinity();
    } else {
      f.translation_m = PositionDistance(est.pose, gt.pose);
      // angularDistance assumes unit quaternions; a hand-built estimate may not be.
      f.rotation_deg = RotationDistanceDeg(
          Rigid3(est.pose.rotation.normalized(), est.pose.translation),
          Rigid3(gt.pose.rotation.normalized(), gt.pose.translation));
      f.success = f.translation_m <= max_t_m && f.rotation_deg <= max_r_deg;
      t_errors.push_back(f.translation_m);
      r_errors.push_back(f.rotation_deg);
    }
    if (f.success) ++e.success;
    e.frames.push_back(f);
  }
  e.success_rate = e.matched > 0 ? static_cast<double>(e.success) / e.matched : 0.0;
  e.translation_m = Stats(std::move(t_errors));
  e.rotation_deg = Stats(std::move(r_errors));
  return e;
}

std::string TrajectoryErrors::Summary() const {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer),
                "matched %d/%d (ground truth %d), success %d (%.1f%%, t <= %g m, r <= %g deg), "
                "t mean %.4f median %.4f rms %.4f max %.4f m, "
                "r mean %.3f median %.3f rms %.3f max %.3f deg%s",
                matched, estimate_count, groundtruth_count, success, 100.0 * success_rate, max_t_m,
                max_r_deg, translation_m.mean, translation_m.median, translation_m.rms,
                translation_m.max, rotation_deg.mean, rotation_deg.median, rotation_deg.rms,
                rotation_deg.max,
                non_finite > 0 ? (", " + std::to_string(non_finite) + " non-finite").c_str() : "");
  return buffer;
}

}  // namespace ulysse
