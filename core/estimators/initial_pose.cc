#include "core/estimators/initial_pose.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

namespace ulysse {
namespace {

std::uint64_t Choose3(std::uint64_t n) { return n < 3 ? 0 : n * (n - 1) * (n - 2) / 6; }
std::uint64_t Choose2(std::uint64_t n) { return n < 2 ? 0 : n * (n - 1) / 2; }

// The triplet of lexicographic rank r among the i < j < k of [0, n).
std::array<int, 3> UnrankTriplet(int n, std::uint64_t r) {
  int i = 0;
  while (r >= Choose2(n - 1 - i)) r -= Choose2(n - 1 - i++);
  int j = i + 1;
  while (r >= static_cast<std::uint64_t>(n - 1 - j)) r -= n - 1 - j++;
  return {i, j, j + 1 + static_cast<int>(r)};
}

// The paper's figure of merit over all correspondences; +inf when an edge is
// behind the camera.
double MeanError(const std::vector<LineMatch>& matches, const Camera& camera,
                 const Rigid3& cam_from_world) {
  double sum = 0;
  for (const LineMatch& m : matches) {
    const Vector2 d = EndpointLineDistances(camera, cam_from_world, m);
    sum += 0.5 * (d[0] + d[1]);
  }
  return sum / static_cast<double>(matches.size());
}

}  // namespace

InitialPoseResult EstimateInitialPose(const std::vector<LineMatch>& correspondences,
                                      const Camera& camera, const InitialPoseOptions& options) {
  InitialPoseResult result;
  const int n = static_cast<int>(correspondences.size());
  if (n < 3) {
    result.message = "need at least 3 correspondences, got " + std::to_string(n);
    return result;
  }
  if (auto bad = camera.Validate()) {
    result.message = "invalid camera: " + *bad;
    return result;
  }
  for (int i = 0; i < n; ++i) {
    const LineMatch& m = correspondences[i];
    if (!m.P1.allFinite() || !m.P2.allFinite() || !m.s1.allFinite() || !m.s2.allFinite()) {
      result.message = "correspondence " + std::to_string(i) + " has non-finite coordinates";
      return result;
    }
  }

  // All triplets when they fit in max_triplets; otherwise max_triplets of them
  // evenly spread over the lexicographic order (deterministic).
  const std::uint64_t total = Choose3(n);
  const std::uint64_t tried =
      options.max_triplets > 0 ? std::min<std::uint64_t>(total, options.max_triplets) : 0;
  int degenerate = 0, solutions = 0;
  std::vector<Rigid3> poses;
  for (std::uint64_t t = 0; t < tried; ++t) {
    const std::uint64_t rank =
        tried == total ? t
                       : static_cast<std::uint64_t>(static_cast<long double>(t) * total / tried);
    const std::array<int, 3> tri = UnrankTriplet(n, rank);
    const std::array<LineMatch, 3> three = {correspondences[tri[0]], correspondences[tri[1]],
                                            correspondences[tri[2]]};
    const int count = SolveP3L(MakeP3LProblem(camera, three), &poses);
    if (count < 0) {
      ++degenerate;
      continue;
    }
    solutions += count;
    for (const Rigid3& pose : poses) {
      if (!pose.IsFinite() || !PassesP3LFilters(camera, pose, three, options.filters)) continue;
      InitialPoseCandidate c;
      c.cam_from_world = pose;
      c.triplet = tri;
      c.mean_error_px = MeanError(correspondences, camera, pose);
      result.candidates.push_back(c);
    }
  }
  for (int i = 0; i < static_cast<int>(result.candidates.size()); ++i) {
    const double e = result.candidates[i].mean_error_px;
    if (std::isfinite(e) && (result.chosen < 0 || e < result.candidates[result.chosen].mean_error_px)) {
      result.chosen = i;
    }
  }

  std::ostringstream msg;
  msg << tried << " of " << total << " triplets (" << degenerate << " degenerate), " << solutions
      << " M1 solutions, " << result.candidates.size() << " passed the filters";
  if (result.chosen < 0) {
    msg << "; no candidate with every edge in front of the camera";
    result.message = msg.str();
    return result;
  }
  const InitialPoseCandidate& best = result.candidates[result.chosen];
  result.refined = EstimateLinePose(correspondences, camera, best.cam_from_world, options.refine);
  result.ok = result.refined.cam_from_world.IsFinite() && std::isfinite(result.refined.mean_error_px) &&
              !result.refined.residuals_px.empty();
  msg << "; chose triplet (" << best.triplet[0] << ", " << best.triplet[1] << ", "
      << best.triplet[2] << ") at " << best.mean_error_px << " px, refined to "
      << result.refined.mean_error_px << " px: " << result.refined.message;
  result.message = msg.str();
  return result;
}

}  // namespace ulysse
