#include "core/estimators/correspondence_matches.h"

#include <string>

#include "core/base/error.h"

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

}  // namespace ulysse
