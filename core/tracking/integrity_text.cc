#include "core/tracking/integrity_text.h"

#include <cmath>
#include <cstdio>

#include "core/base/format.h"

namespace ulysse {

namespace {
void Append(std::string* out, const char* format, double a, double b = 0) {
  if (!out->empty()) *out += "  ";
  *out += Format(format, a, b);
}
}  // namespace

std::string IntegrityText(const IntegrityFigures& f) {
  std::string out;
  if (std::isfinite(f.innovation_sigma)) {
    Append(&out, f.from_odometry ? "odometry %.1f/%.1f sigma" : "motion model %.1f/%.1f sigma",
           f.innovation_sigma, f.innovation_gate);
  }
  if (std::isfinite(f.rival_ratio)) {
    Append(&out, f.rival_excluded ? "rival %.0f%% %.2f m away, excluded" : "rival %.0f%% %.2f m away",
           100 * f.rival_ratio, f.rival_distance_m);
  }
  if (std::isfinite(f.coverage)) Append(&out, "cover %.0f%%", 100 * f.coverage);
  if (std::isfinite(f.spread)) Append(&out, "spread %.0f%%", 100 * f.spread);
  if (std::isfinite(f.twin_shift_m)) Append(&out, "twins %.0f mm", 1000 * f.twin_shift_m);
  if (std::isfinite(f.leave_out_shift_m)) Append(&out, "leave-out %.0f mm", 1000 * f.leave_out_shift_m);
  if (std::isfinite(f.position_sigma_m)) {
    Append(&out, "sd %.0f mm %.2f deg", 1000 * f.position_sigma_m, f.rotation_sigma_deg);
  }
  if (!out.empty()) out += f.fused ? "  fused" : "  refused";
  return out;
}

std::string LastTrustedText(long long age_frames, double age_s) {
  char buf[96];
  if (std::isfinite(age_s)) {
    std::snprintf(buf, sizeof buf, "showing the last trusted pose, %lld frames (%.1f s) old", age_frames, age_s);
  } else {
    std::snprintf(buf, sizeof buf, "showing the last trusted pose, %lld frames old", age_frames);
  }
  return buf;
}

}  // namespace ulysse
