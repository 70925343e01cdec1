#include "core/tracking/solution_separation.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>
#include <utility>

#include "core/tracking/face_border.h"

namespace ulysse {

std::string TwinsUncheckedReason(const SolutionSeparation& s, const IntegrityOptions& o) {
  return "the pose rests on " + std::to_string(s.twin_matches) +
         " matches a parallel line beside could stand for, and the " + std::to_string(s.twin_free_matches) +
         " others are too few to fit it without them (OK needs " + std::to_string(o.min_twin_free_matches) + ")";
}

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
  s.twin_free_matches = static_cast<int>(free.size());
  if (s.twin_matches > 0 && static_cast<int>(free.size()) >= integrity.min_twin_free_matches) {
    if (const auto shift = refit_shift(free)) std::tie(s.twin_shift_m, s.twin_shift_deg) = *shift;
  }
  // ...and without each of the longest matches in turn (every match when
  // pairs are left out too: the pairs are chosen by each match's pull).
  const size_t n = fit.matches.size();
  const size_t pairs_among = integrity.leave_out_pairs_among > 1 ? integrity.leave_out_pairs_among : 0;
  if ((integrity.leave_out_longest > 0 || integrity.leave_out_strongest > 0 || pairs_among > 0) &&
      static_cast<int>(n) > integrity.min_twin_free_matches) {
    std::vector<std::pair<double, size_t>> by_length;
    for (size_t i = 0; i < n; ++i) {
      const LineMatch& m = fit.matches[i].match;
      by_length.push_back({(m.s2 - m.s1).norm(), i});
    }
    const size_t k = pairs_among > 0 ? n : std::min(n, static_cast<size_t>(integrity.leave_out_longest));
    std::partial_sort(by_length.begin(), by_length.begin() + k, by_length.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    // A shift as a pull: in units of the separation bound.
    auto in_bound_units = [&](double m, double deg) {
      return m / integrity.max_twin_shift_m + deg / std::max(1e-9, integrity.max_twin_shift_deg);
    };
    std::vector<size_t> refit;  // the matches the pose is fitted again without
    for (size_t j = 0; j < k; ++j) refit.push_back(by_length[j].second);
    // ...and those the linearised fit says hold it most (a near edge matched
    // to a neighbouring line is not always among the longest).
    if (pairs_among == 0 && integrity.leave_out_strongest > 0) {
      std::vector<LineMatch> all;
      for (const M4Match& m : fit.matches) all.push_back(m.match);
      LinePoseOptions o = m2;
      o.prior.reset();
      const std::vector<Vector6> shifts = LeaveOneOutShifts(all, camera, fit.cam_from_world, o);
      std::vector<std::pair<double, size_t>> by_pull;
      for (size_t i = 0; i < n; ++i) {
        if (std::find(refit.begin(), refit.end(), i) != refit.end() || !shifts[i].allFinite()) continue;
        by_pull.push_back({in_bound_units(shifts[i].head<3>().norm(), Rad2Deg(shifts[i].tail<3>().norm())), i});
      }
      const size_t strongest = std::min(by_pull.size(), static_cast<size_t>(integrity.leave_out_strongest));
      std::partial_sort(by_pull.begin(), by_pull.begin() + strongest, by_pull.end(),
                        [](const auto& a, const auto& b) { return a.first > b.first; });
      for (size_t j = 0; j < strongest; ++j) refit.push_back(by_pull[j].second);
    }
    std::vector<LineMatch> rest;
    auto without = [&](size_t a, size_t b) {
      rest.clear();
      for (size_t i = 0; i < n; ++i) {
        if (i != a && i != b) rest.push_back(fit.matches[i].match);
      }
      return refit_shift(rest);
    };
    // The farthest refit (NaN until one is fitted).
    auto keep_farthest = [](const std::pair<double, double>& shift, double* m, double* deg) {
      *m = std::isfinite(*m) ? std::max(*m, shift.first) : shift.first;
      *deg = std::isfinite(*deg) ? std::max(*deg, shift.second) : shift.second;
    };
    std::vector<std::pair<double, size_t>> pull;  // a match's shift when left out, in units of the bound
    for (const size_t i : refit) {
      const auto shift = without(i, i);
      if (!shift) continue;
      keep_farthest(*shift, &s.leave_out_shift_m, &s.leave_out_shift_deg);
      pull.push_back({in_bound_units(shift->first, shift->second), i});
    }
    const size_t m = std::min(pull.size(), pairs_among);
    std::partial_sort(pull.begin(), pull.begin() + m, pull.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    for (size_t a = 0; a < m; ++a) {
      for (size_t b = a + 1; b < m; ++b) {
        if (const auto shift = without(pull[a].second, pull[b].second)) {
          keep_farthest(*shift, &s.pair_out_shift_m, &s.pair_out_shift_deg);
        }
      }
    }
  }
  return s;
}

}  // namespace ulysse
