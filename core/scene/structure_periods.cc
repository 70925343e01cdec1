#include "core/scene/structure_periods.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace ulysse {
namespace {

using Key = std::tuple<long long, long long, long long>;

Key Bin(const Vector3& v, double cell) {
  return {std::llround(v.x() / cell), std::llround(v.y() / cell), std::llround(v.z() / cell)};
}

// One sign of +-v: the first clearly non-zero component positive.
Vector3 Canonical(const Vector3& v, double tolerance) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) > tolerance) return v[i] > 0 ? v : Vector3(-v);
  }
  return v;
}

}  // namespace

std::vector<StructurePeriod> FindStructurePeriods(const SiteModel& model, const StructurePeriodOptions& o) {
  struct EdgeGeometry {
    Vector3 a, b, mid, dir;
    double length;
  };
  std::vector<EdgeGeometry> edges;
  const double tol = std::max(1e-4, o.tolerance_m);
  // Edges grouped by direction (sign-free) and length, so that only possible
  // twins are paired.
  std::map<Key, std::vector<int>> groups;
  for (const ModelEdge& e : model.edges) {
    const Vector3 a = model.vertices[e.v1], b = model.vertices[e.v2];
    const double length = (b - a).norm();
    if (!(length > tol)) continue;
    const Vector3 dir = Canonical((b - a) / length, 1e-6);
    edges.push_back({a, b, 0.5 * (a + b), dir, length});
    const Vector3 key(dir.x() / 0.02, dir.y() / 0.02, dir.z() / 0.02);  // ~1 degree cells
    groups[{std::llround(key.x()), std::llround(key.y()), std::llround(key.z() * 1000 + length / tol)}]
        .push_back(static_cast<int>(edges.size()) - 1);
  }
  if (edges.empty()) return {};
  const Vector3 up = o.up.norm() > 1e-12 ? Vector3(o.up.normalized()) : Vector3::UnitY();

  // Shift bins -> the edges that have a twin there (each edge counted once).
  struct Votes {
    std::set<int> edges;
    Vector3 sum = Vector3::Zero();
    int pairs = 0;
  };
  std::map<Key, Votes> votes;
  for (const auto& [key, members] : groups) {
    for (size_t i = 0; i < members.size(); ++i) {
      for (size_t j = i + 1; j < members.size(); ++j) {
        const EdgeGeometry& p = edges[members[i]];
        const EdgeGeometry& q = edges[members[j]];
        if (std::abs(p.length - q.length) > tol) continue;
        if (p.dir.cross(q.dir).norm() > 0.02) continue;
        const Vector3 shift = Canonical(q.mid - p.mid, tol);
        const double n = shift.norm();
        if (n < o.min_shift_m || n > o.max_shift_m) continue;
        if (o.horizontal_only && std::abs(shift.dot(up)) > tol) continue;
        // A twin, not a neighbour on the same line: the shift is not along the edge.
        if (std::abs(shift.normalized().dot(p.dir)) > 0.999) continue;
        Votes& v = votes[Bin(shift, tol * 2)];
        v.edges.insert(members[i]);
        v.edges.insert(members[j]);
        v.sum += shift;
        ++v.pairs;
      }
    }
  }
  std::vector<StructurePeriod> periods;
  const int need = std::max(o.min_support, static_cast<int>(std::ceil(o.min_fraction * edges.size())));
  for (const auto& [key, v] : votes) {
    const int support = static_cast<int>(v.edges.size());
    if (support < need) continue;
    periods.push_back({v.sum / v.pairs, support, static_cast<double>(support) / edges.size()});
  }
  std::sort(periods.begin(), periods.end(),
            [](const StructurePeriod& a, const StructurePeriod& b) { return a.support > b.support; });
  // Neighbouring bins of one shift: keep the strongest.
  std::vector<StructurePeriod> kept;
  for (const StructurePeriod& p : periods) {
    bool near = false;
    for (const StructurePeriod& k : kept) near = near || (p.shift - k.shift).norm() < 3 * tol;
    if (!near) kept.push_back(p);
    if (static_cast<int>(kept.size()) >= o.max_periods) break;
  }
  return kept;
}

}  // namespace ulysse
