#pragma once
// A small hand-built scene for tests: three boxes on the floor, seen by a
// level camera 1 m up looking along -z (the Localizer's and M4's tests).
#include <memory>

#include "core/geometry/rigid3.h"
#include "core/scene/site_model.h"

namespace ulysse::testing {

// Adds an axis-aligned box; faces wound so that normals point outwards.
inline void AddBox(SiteModel* m, const Vector3& lo, const Vector3& hi) {
  const int base = static_cast<int>(m->vertices.size());
  for (int i = 0; i < 8; ++i) {
    m->vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                             i & 4 ? hi.z() : lo.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const int first_face = static_cast<int>(m->faces.size());
  for (const auto& q : quads) {
    ModelFace f;
    for (int k : q) f.vertices.push_back(base + k);
    const Vector3 a = m->vertices[f.vertices[0]], b = m->vertices[f.vertices[1]],
                  c = m->vertices[f.vertices[2]];
    f.normal = (b - a).cross(c - a).normalized();
    m->faces.push_back(f);
  }
  for (int fi = first_face; fi < static_cast<int>(m->faces.size()); ++fi) {
    const auto& vs = m->faces[fi].vertices;
    for (size_t k = 0; k < vs.size(); ++k) {
      const int a = vs[k], b = vs[(k + 1) % vs.size()];
      bool found = false;
      for (auto& e : m->edges) {
        if ((e.v1 == a && e.v2 == b) || (e.v1 == b && e.v2 == a)) {
          e.faces.push_back(fi);
          found = true;
        }
      }
      if (!found) {
        ModelEdge e;
        e.id = static_cast<int>(m->edges.size());
        e.v1 = a;
        e.v2 = b;
        e.faces = {fi};
        m->edges.push_back(e);
      }
    }
  }
}

inline std::shared_ptr<SiteModel> TwoBoxes() {
  auto m = std::make_shared<SiteModel>();
  m->name = "two-boxes";
  AddBox(m.get(), {-1.0, 0.0, -4.0}, {-0.2, 0.8, -3.2});
  AddBox(m.get(), {0.3, 0.0, -5.0}, {1.2, 1.2, -4.0});
  AddBox(m.get(), {-0.4, 0.0, -6.5}, {0.2, 1.6, -6.0});
  return m;
}

// Camera at (x, 1, z) with heading `yaw_deg` about world +y, looking along -z at 0.
inline Rigid3 Pose(double x, double z, double yaw_deg) {
  Matrix3 level;
  level.col(0) = Vector3(1, 0, 0);
  level.col(1) = Vector3(0, -1, 0);
  level.col(2) = Vector3(0, 0, -1);
  return Rigid3(AxisAngle(Vector3::UnitY(), Deg2Rad(yaw_deg)) * level, Vector3(x, 1.0, z));
}

}  // namespace ulysse::testing
