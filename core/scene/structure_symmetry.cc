#include "core/scene/structure_symmetry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <unordered_map>

#include <Eigen/Eigenvalues>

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

struct KeyHash {
  size_t operator()(const Key& k) const {
    return std::hash<long long>()(std::get<0>(k) * 73856093LL ^ std::get<1>(k) * 19349663LL ^
                                  std::get<2>(k) * 83492791LL);
  }
};

// Edges by the cell of their midpoint, for "is there an edge here" lookups.
class EdgeIndex {
 public:
  EdgeIndex(const SiteModel& model, double tolerance) : model_(model), tol_(tolerance) {
    for (size_t i = 0; i < model.edges.size(); ++i) {
      const Vector3 mid = 0.5 * (model.vertices[model.edges[i].v1] + model.vertices[model.edges[i].v2]);
      cells_[Bin(mid, tol_)].push_back(static_cast<int>(i));
    }
  }
  bool Has(const Vector3& a, const Vector3& b) const {
    const Key k = Bin(0.5 * (a + b), tol_);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find({std::get<0>(k) + dx, std::get<1>(k) + dy, std::get<2>(k) + dz});
          if (it == cells_.end()) continue;
          for (int e : it->second) {
            const Vector3& p = model_.vertices[model_.edges[e].v1];
            const Vector3& q = model_.vertices[model_.edges[e].v2];
            if (((p - a).norm() < tol_ && (q - b).norm() < tol_) || ((p - b).norm() < tol_ && (q - a).norm() < tol_)) {
              return true;
            }
          }
        }
    return false;
  }

 private:
  const SiteModel& model_;
  double tol_;
  std::unordered_map<Key, std::vector<int>, KeyHash> cells_;
};

int Support(const SiteModel& model, const EdgeIndex& index, const Rigid3& S) {
  int n = 0;
  for (const ModelEdge& e : model.edges) {
    n += index.Has(S * model.vertices[e.v1], S * model.vertices[e.v2]) ? 1 : 0;
  }
  return n;
}

Rigid3 HalfTurn(const Vector3& axis, const Vector3& centre) {
  const Matrix3 R = AxisAngle(axis.normalized(), M_PI);
  return Rigid3(R, centre - R * centre);
}

}  // namespace

std::vector<Rigid3> StructureSymmetry::Moves() const {
  if (kind == Kind::kTranslation) return {world_from_world, world_from_world.Inverse()};
  return {world_from_world};
}

std::string StructureSymmetry::Describe() const {
  char buf[160];
  if (kind == Kind::kTranslation) {
    std::snprintf(buf, sizeof buf, "shift %.2f %.2f %.2f m", shift.x(), shift.y(), shift.z());
  } else {
    std::snprintf(buf, sizeof buf, "half-turn about (%.2f, %.2f, %.2f) through (%.2f, %.2f, %.2f)", axis.x(),
                  axis.y(), axis.z(), centre.x(), centre.y(), centre.z());
  }
  return buf;
}

int SymmetrySupport(const SiteModel& model, const Rigid3& S, double tolerance_m) {
  const EdgeIndex index(model, std::max(1e-4, tolerance_m));
  return Support(model, index, S);
}

std::vector<StructureSymmetry> FindStructureSymmetries(const SiteModel& model, const StructureSymmetryOptions& o) {
  const double tol = std::max(1e-4, o.tolerance_m);
  const Vector3 up = o.up.norm() > 1e-12 ? Vector3(o.up.normalized()) : Vector3::UnitY();
  struct EdgeGeometry {
    Vector3 mid, dir;
    double length;
  };
  std::vector<EdgeGeometry> edges;
  // Edges grouped by direction (sign-free) and length, so that only possible
  // twins are paired.
  std::map<Key, std::vector<int>> groups;
  for (const ModelEdge& e : model.edges) {
    const Vector3 a = model.vertices[e.v1], b = model.vertices[e.v2];
    const double length = (b - a).norm();
    if (!(length > tol)) continue;
    const Vector3 dir = Canonical((b - a) / length, 1e-6);
    edges.push_back({0.5 * (a + b), dir, length});
    groups[{std::llround(dir.x() / 0.02), std::llround(dir.y() / 0.02),
            std::llround(dir.z() / 0.02) * 100000 + std::llround(length / tol)}]
        .push_back(static_cast<int>(edges.size()) - 1);
  }
  if (edges.size() < 2) return {};
  const int need = std::max(o.min_support, static_cast<int>(std::ceil(o.min_fraction * model.edges.size())));

  // Candidates by vote over twin pairs: the shift between them, and (planar)
  // the floor point midway, the centre of a half-turn about the vertical.
  std::map<Key, std::pair<Vector3, int>> shift_votes, centre_votes;
  for (const auto& [key, members] : groups) {
    for (size_t i = 0; i < members.size(); ++i) {
      for (size_t j = i + 1; j < members.size(); ++j) {
        const EdgeGeometry& p = edges[members[i]];
        const EdgeGeometry& q = edges[members[j]];
        if (std::abs(p.length - q.length) > tol || p.dir.cross(q.dir).norm() > 0.02) continue;
        const Vector3 shift = Canonical(q.mid - p.mid, tol);
        const double n = shift.norm();
        const bool horizontal = std::abs(shift.dot(up)) <= tol;
        if (n >= o.min_shift_m && n <= o.max_shift_m && (!o.planar || horizontal) &&
            std::abs(shift.normalized().dot(p.dir)) < 0.999) {
          // try_emplace, not []: a default Eigen vector is uninitialised.
          auto& v = shift_votes.try_emplace(Bin(shift, 2 * tol), Vector3::Zero(), 0).first->second;
          v.first += shift;
          ++v.second;
        }
        if (o.planar && horizontal) {
          Vector3 c = 0.5 * (p.mid + q.mid);
          c -= up * c.dot(up);
          auto& v = centre_votes.try_emplace(Bin(c, 2 * tol), Vector3::Zero(), 0).first->second;
          v.first += c;
          ++v.second;
        }
      }
    }
  }
  auto strongest = [](const std::map<Key, std::pair<Vector3, int>>& votes, size_t count) {
    std::vector<std::pair<Vector3, int>> v;
    for (const auto& [key, vote] : votes) v.push_back({vote.first / vote.second, vote.second});
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    if (v.size() > count) v.resize(count);
    return v;
  };
  const EdgeIndex index(model, tol);
  std::vector<StructureSymmetry> found;
  auto consider = [&](StructureSymmetry s) {
    s.support = Support(model, index, s.world_from_world);
    s.fraction = static_cast<double>(s.support) / model.edges.size();
    if (s.support < need) return;
    for (const StructureSymmetry& k : found) {
      if (k.kind == s.kind && PositionDistance(k.world_from_world, s.world_from_world) < 3 * tol &&
          RotationDistanceDeg(k.world_from_world, s.world_from_world) < 1.0) {
        return;
      }
    }
    found.push_back(s);
  };
  for (const auto& [shift, votes] : strongest(shift_votes, 16)) {
    StructureSymmetry s;
    s.kind = StructureSymmetry::Kind::kTranslation;
    s.shift = shift;
    s.world_from_world = Rigid3(Eigen::Quaterniond::Identity(), shift);
    consider(s);
  }
  if (o.planar) {
    for (const auto& [centre, votes] : strongest(centre_votes, 16)) {
      StructureSymmetry s;
      s.kind = StructureSymmetry::Kind::kHalfTurn;
      s.axis = up;
      s.centre = centre;
      s.world_from_world = HalfTurn(up, centre);
      consider(s);
    }
  } else {
    // Half-turns about the principal axes of the vertices through their centre.
    Vector3 centre = Vector3::Zero();
    for (const Vector3& v : model.vertices) centre += v;
    centre /= std::max<size_t>(1, model.vertices.size());
    Matrix3 cov = Matrix3::Zero();
    for (const Vector3& v : model.vertices) cov += (v - centre) * (v - centre).transpose();
    const Eigen::SelfAdjointEigenSolver<Matrix3> eig(cov);
    for (int k = 0; k < 3; ++k) {
      StructureSymmetry s;
      s.kind = StructureSymmetry::Kind::kHalfTurn;
      s.axis = eig.eigenvectors().col(k).normalized();
      s.centre = centre;
      s.world_from_world = HalfTurn(s.axis, centre);
      consider(s);
    }
  }
  std::sort(found.begin(), found.end(),
            [](const StructureSymmetry& a, const StructureSymmetry& b) { return a.support > b.support; });
  if (static_cast<int>(found.size()) > o.max_symmetries) found.resize(o.max_symmetries);
  return found;
}

}  // namespace ulysse
