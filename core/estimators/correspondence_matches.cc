#include "core/estimators/correspondence_matches.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/base/error.h"
#include "core/scene/edge_selection.h"
#include "core/scene/visibility.h"

namespace ulysse {

std::vector<LineMatch> MatchesFromCorrespondences(const SiteModel& model, const Camera& camera,
                                                  const std::vector<Correspondence>& correspondences) {
  std::vector<LineMatch> matches;
  matches.reserve(correspondences.size());
  for (size_t k = 0; k < correspondences.size(); ++k) {
    const Correspondence& c = correspondences[k];
    const std::string which = "correspondence " + std::to_string(k + 1) + " (edge [" +
                              std::to_string(c.point_i) + ", " + std::to_string(c.point_j) + "])";
    const auto edge = model.EdgeByPoints(c.point_i, c.point_j);
    if (!edge) throw Error(which + ": the model has no such edge");
    if (!c.s1.allFinite() || !c.s2.allFinite()) throw Error(which + ": segment is not finite");
    if ((c.s1 - c.s2).norm() < 1.0) throw Error(which + ": segment is shorter than 1 px");
    LineMatch m;
    m.edge_id = *edge;
    m.P1 = model.vertices[c.point_i];
    m.P2 = model.vertices[c.point_j];
    m.s1 = camera.Undistort(c.s1);
    m.s2 = camera.Undistort(c.s2);
    matches.push_back(m);
  }
  return matches;
}

std::vector<Correspondence> CorrespondencesAtPose(const SiteModel& model, const Camera& camera,
                                                  const Rigid3& cam_from_world, int max_edges,
                                                  double noise_px, unsigned seed) {
  std::vector<VisibleEdge> longest;  // the longest visible piece of each edge
  for (const VisibleEdge& v : VisibleEdges(model, camera, cam_from_world)) {
    auto it = std::find_if(longest.begin(), longest.end(),
                           [&](const VisibleEdge& p) { return p.edge_id == v.edge_id; });
    if (it == longest.end()) {
      longest.push_back(v);
    } else if ((v.p2 - v.p1).norm() > (it->p2 - it->p1).norm()) {
      *it = v;
    }
  }
  std::vector<EdgeCandidate> candidates;
  for (const VisibleEdge& v : longest) {
    const ModelEdge& e = model.edges[v.edge_id];
    candidates.push_back({v.edge_id, v.p1, v.p2, (model.vertices[e.v2] - model.vertices[e.v1]).normalized()});
  }
  EdgeSelectionOptions selection;
  selection.count = max_edges > 0 ? max_edges : int(candidates.size());
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px > 0 ? noise_px : 1.0);
  auto jitter = [&] { return noise_px > 0 ? Vector2(noise(rng), noise(rng)) : Vector2::Zero(); };
  std::vector<Correspondence> out;
  for (int k : SelectSpreadEdges(candidates, std::hypot(camera.width, camera.height), selection)) {
    const VisibleEdge& v = longest[k];
    const ModelEdge& e = model.edges[v.edge_id];
    // Orient the segment like the edge (v1 -> v2) so that files read naturally.
    const bool reversed = (model.vertices[e.v1] - v.P1).norm() > (model.vertices[e.v1] - v.P2).norm();
    Correspondence c;
    c.point_i = e.v1;
    c.point_j = e.v2;
    c.s1 = camera.Distort(reversed ? v.p2 : v.p1) + jitter();
    c.s2 = camera.Distort(reversed ? v.p1 : v.p2) + jitter();
    out.push_back(c);
  }
  return out;
}

}  // namespace ulysse
