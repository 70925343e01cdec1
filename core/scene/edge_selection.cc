#include "core/scene/edge_selection.h"

#include <algorithm>
#include <cmath>

namespace ulysse {

std::vector<int> SelectSpreadEdges(const std::vector<EdgeCandidate>& candidates,
                                   double image_diagonal_px, const EdgeSelectionOptions& options) {
  double longest = 0;
  for (const EdgeCandidate& c : candidates) longest = std::max(longest, (c.b - c.a).norm());
  const double same_cos = std::cos(Deg2Rad(options.same_direction_deg));

  std::vector<int> chosen;
  std::vector<Vector3> directions;  // one per distinct direction chosen
  std::vector<bool> used(candidates.size(), false);
  auto is_new_direction = [&](const Vector3& d) {
    for (const Vector3& o : directions) {
      if (std::abs(o.dot(d)) > same_cos) return false;
    }
    return true;
  };
  while (int(chosen.size()) < options.count) {
    // Until enough directions are covered, only a new one may be taken, if any is left.
    bool want_new = int(directions.size()) < options.min_directions;
    if (want_new) {
      bool any_new = false;
      for (size_t k = 0; k < candidates.size() && !any_new; ++k) {
        any_new = !used[k] && is_new_direction(candidates[k].direction);
      }
      want_new = any_new;
    }
    int best = -1;
    double best_score = -1;
    for (size_t k = 0; k < candidates.size(); ++k) {
      const EdgeCandidate& c = candidates[k];
      if (used[k] || longest <= 0) continue;
      const bool fresh = is_new_direction(c.direction);
      if (want_new && !fresh) continue;
      bool same_edge = false;
      double spread = 1.0;
      const Vector2 mid = 0.5 * (c.a + c.b);
      for (int o : chosen) {
        same_edge |= candidates[o].edge_id == c.edge_id;
        const Vector2 other_mid = 0.5 * (candidates[o].a + candidates[o].b);
        spread = std::min(spread, (other_mid - mid).norm() / (0.5 * image_diagonal_px));
      }
      if (same_edge) continue;
      const double score = ((c.b - c.a).norm() / longest) * (0.3 + spread) * (fresh ? 1.0 : 0.5);
      if (score > best_score) {
        best_score = score;
        best = int(k);
      }
    }
    if (best < 0) break;
    used[best] = true;
    if (is_new_direction(candidates[best].direction)) directions.push_back(candidates[best].direction);
    chosen.push_back(best);
  }
  return chosen;
}

}  // namespace ulysse
