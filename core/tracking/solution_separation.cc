#include "core/tracking/solution_separation.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>
#include <utility>

#include "core/tracking/face_border.h"

namespace ulysse {

SolutionSeparation MeasureSolutionSeparation(const M4Outcome& fit, const std::vector<Segment>& segments,
                                             const Camera& camera, const LinePoseOptions& m2,
                                             const IntegrityOptions& integrity, const FaceBorderOptions& face_border) {
  SolutionSeparation s;
  if (!integrity.enabled || !(integrity.max_twin_shift_m > 0) || !fit.valid) return s;
  const Rigid3 estimate = fit.cam_from_world.Inverse();
  // The pose fitted again (M2, no prior) on a subset of the matches; how far
  // it lies from the estimate (nullopt: no pose).
  auto refit_shift = [&](const std::vector<LineMatch>& subset) -> std::optional<std::pair<double, double>> {
    LinePoseOptions o = m2;
    o.compute_covariance = false;
    o.prior.reset();
    const LinePoseSummary without = EstimateLinePose(subset, camera, fit.cam_from_world, o);
    if (!without.cam_from_world.IsFinite()) return std::nullopt;
    const Rigid3 pose = without.cam_from_world.Inverse();
    return std::pair{PositionDistance(pose, estimate), RotationDistanceDeg(pose, estimate)};
  };
  // Matches that are a choice between two parallel lines: without them the
  // pose must stay put.
  std::vector<int> segment_of;
  for (const M4Match& m : fit.matches) segment_of.push_back(m.segment_index);
  const std::vector<char> twin = HasParallelTwin(segments, segment_of, face_border);
  std::vector<LineMatch> free;
  for (size_t i = 0; i < fit.matches.size(); ++i) {
    if (twin[i]) ++s.twin_matches;
    else free.push_back(fit.matches[i].match);
  }
  if (s.twin_matches > 0 && static_cast<int>(free.size()) >= integrity.min_twin_free_matches) {
    if (const auto shift = refit_shift(free)) std::tie(s.twin_shift_m, s.twin_shift_deg) = *shift;
  }
  // ...and without each of the longest matches in turn.
  if (integrity.leave_out_longest > 0 && static_cast<int>(fit.matches.size()) > integrity.min_twin_free_matches) {
    std::vector<std::pair<double, size_t>> by_length;
    for (size_t i = 0; i < fit.matches.size(); ++i) {
      const LineMatch& m = fit.matches[i].match;
      by_length.push_back({(m.s2 - m.s1).norm(), i});
    }
    const size_t k = std::min(by_length.size(), static_cast<size_t>(integrity.leave_out_longest));
    std::partial_sort(by_length.begin(), by_length.begin() + k, by_length.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<LineMatch> rest;
    for (size_t j = 0; j < k; ++j) {
      rest.clear();
      for (size_t i = 0; i < fit.matches.size(); ++i) {
        if (i != by_length[j].second) rest.push_back(fit.matches[i].match);
      }
      const auto shift = refit_shift(rest);
      if (!shift) continue;
      // The farthest of them (NaN until one is fitted).
      s.leave_out_shift_m = std::isfinite(s.leave_out_shift_m) ? std::max(s.leave_out_shift_m, shift->first)
                                                              : shift->first;
      s.leave_out_shift_deg = std::isfinite(s.leave_out_shift_deg) ? std::max(s.leave_out_shift_deg, shift->second)
                                                                  : shift->second;
    }
  }
  return s;
}

}  // namespace ulysse
