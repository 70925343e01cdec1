#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <string>

#include "core/estimators/synthetic_lines.h"
#include "core/scene/model_loader.h"
#include "core/scene/visibility.h"

namespace ulysse {
namespace {


// cam_from_world of a camera at `eye` looking at `target` (image y down).
Rigid3 LookAt(const Vector3& eye, const Vector3& target, const Vector3& up = Vector3(0, 0, 1)) {
  const Vector3 z = (target - eye).normalized();
  const Vector3 x = z.cross(up).normalized();
  const Vector3 y = z.cross(x);
  Matrix3 world_from_cam;
  world_from_cam << x, y, z;
  return Rigid3(world_from_cam.transpose(), -(world_from_cam.transpose() * eye));
}

// A unit cube centred at the origin, faces wound counter-clockwise from outside.
const char* kCube =
    "V1\n8\n"
    "-0.5 -0.5 -0.5\n0.5 -0.5 -0.5\n-0.5 0.5 -0.5\n0.5 0.5 -0.5\n"
    "-0.5 -0.5 0.5\n0.5 -0.5 0.5\n-0.5 0.5 0.5\n0.5 0.5 0.5\n"
    "0\n0\n6\n4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n4 0 2 3 1\n4 4 5 7 6\n";

SiteModel CubeWithLine(const Vector3& a, const Vector3& b) {
  std::string text(kCube);
  text.replace(text.find("8\n"), 2, "10\n");
  const size_t lines = text.find("0\n0\n6\n");
  std::ostringstream extra;
  extra << a.x() << " " << a.y() << " " << a.z() << "\n" << b.x() << " " << b.y() << " " << b.z() << "\n1\n8 9\n";
  text.replace(lines, 2, extra.str());
  return LoadCaoFromFiles({{"cube_line.cao", text}}, "cube_line.cao");
}

TEST(Visibility, CubeFromOutsideShowsNineEdgesAndHidesTheBackOnes) {
  const SiteModel cube = LoadCaoFromFiles({{"cube.cao", kCube}}, "cube.cao");
  ASSERT_EQ(cube.edges.size(), 12u);
  for (const ModelFace& f : cube.faces) EXPECT_GT(f.normal.dot(cube.vertices[f.vertices[0]]), 0);
  const Vector3 eye(2.1, -3.3, 2.6);
  const Camera cam = DefaultSyntheticCamera();
  const Rigid3 pose = LookAt(eye, Vector3(0.05, 0.02, -0.03));

  // Independent expectation: an edge is seen iff one of its faces faces the eye.
  std::set<int> expected;
  for (const ModelEdge& e : cube.edges) {
    for (int f : e.faces) {
      if (cube.faces[f].normal.dot(eye - cube.vertices[cube.faces[f].vertices[0]]) > 0) expected.insert(e.id);
    }
  }
  ASSERT_EQ(expected.size(), 9u);

  const std::vector<VisibleEdge> visible = VisibleEdges(cube, cam, pose);
  std::set<int> ids;
  int silhouettes = 0;
  for (const VisibleEdge& v : visible) {
    ids.insert(v.edge_id);
    const ModelEdge& e = cube.edges[v.edge_id];
    // A convex body hides nothing of its front edges: each piece is whole.
    EXPECT_LT((v.P1 - cube.vertices[e.v1]).norm(), 1e-9);
    EXPECT_LT((v.P2 - cube.vertices[e.v2]).norm(), 1e-9);
    EXPECT_LT((v.p1 - cam.ProjectIdeal(pose * v.P1)).norm(), 1e-9);
    int front = 0;
    for (int f : e.faces) front += cube.faces[f].normal.dot(eye - cube.vertices[cube.faces[f].vertices[0]]) > 0;
    silhouettes += front == 1;
  }
  EXPECT_EQ(visible.size(), 9u);
  EXPECT_EQ(ids, expected);
  EXPECT_EQ(silhouettes, 6);  // front/back edges are visible

  // Without back-face culling, occlusion alone hides the 3 back edges.
  VisibilityOptions no_cull;
  no_cull.cull_back_faces = false;
  std::set<int> ids_occlusion;
  for (const VisibleEdge& v : VisibleEdges(cube, cam, pose, no_cull)) ids_occlusion.insert(v.edge_id);
  EXPECT_EQ(ids_occlusion, expected);

  // With neither, all 12 are returned.
  no_cull.occlusion = false;
  EXPECT_EQ(VisibleEdges(cube, cam, pose, no_cull).size(), 12u);
}

// The cube's edges seen from outside: the three between two visible faces
// have faces on both sides in the image; the six of the outline have the
// cube on one side, the side of its projected centre.
TEST(Visibility, FaceSideIsTheSideOfTheVisibleFaces) {
  const SiteModel cube = LoadCaoFromFiles({{"cube.cao", kCube}}, "cube.cao");
  const Vector3 eye(2.1, -3.3, 2.6);
  const Camera cam = DefaultSyntheticCamera();
  const Rigid3 pose = LookAt(eye, Vector3(0.05, 0.02, -0.03));
  const Vector2 centre = cam.ProjectIdeal(pose * Vector3::Zero());
  int creases = 0, outline = 0;
  for (const VisibleEdge& v : VisibleEdges(cube, cam, pose)) {
    int front = 0;
    for (int f : cube.edges[v.edge_id].faces) {
      front += cube.faces[f].normal.dot(eye - cube.vertices[cube.faces[f].vertices[0]]) > 0;
    }
    if (front == 2) {
      ++creases;
      EXPECT_EQ(v.face_side, 0) << "edge " << v.edge_id;
      EXPECT_TRUE(v.crease) << "edge " << v.edge_id;
      continue;
    }
    ++outline;
    const Vector2 d = v.p2 - v.p1, c = centre - v.p1;
    const int centre_side = d.x() * c.y() - d.y() * c.x() > 0 ? 1 : -1;
    EXPECT_EQ(v.face_side, centre_side) << "edge " << v.edge_id;
    EXPECT_FALSE(v.crease) << "edge " << v.edge_id;
  }
  EXPECT_EQ(creases, 3);
  EXPECT_EQ(outline, 6);
  // A free line has no face.
  const SiteModel with_line = CubeWithLine(Vector3(-1, -1, 1.5), Vector3(1, 1, 1.5));
  bool seen_line = false;
  for (const VisibleEdge& v : VisibleEdges(with_line, cam, pose)) {
    if (!with_line.edges[v.edge_id].faces.empty()) continue;
    seen_line = true;
    EXPECT_EQ(v.face_side, 0);
    EXPECT_FALSE(v.crease);
  }
  EXPECT_TRUE(seen_line);
}

TEST(Visibility, LineBehindCubeSplitsIntoTwoPieces) {
  // Seen from (0, -5, 0), the line y = 2 is hidden where the ray crosses the
  // cube's front face |x| <= 0.5 at y = -0.5: |x| <= 0.5 * 7 / 4.5.
  const SiteModel m = CubeWithLine(Vector3(-3, 2, 0), Vector3(3, 2, 0));
  const int line = *m.EdgeByPoints(8, 9);
  EXPECT_TRUE(m.edges[line].faces.empty());
  const Rigid3 pose = LookAt(Vector3(0, -5, 0), Vector3(0, 0, 0));
  std::vector<VisibleEdge> pieces;
  for (const VisibleEdge& v : VisibleEdges(m, DefaultSyntheticCamera(), pose)) {
    if (v.edge_id == line) pieces.push_back(v);
  }
  ASSERT_EQ(pieces.size(), 2u);
  const double x = 0.5 * 7 / 4.5;
  EXPECT_LT((pieces[0].P1 - Vector3(-3, 2, 0)).norm(), 1e-9);
  EXPECT_LT((pieces[0].P2 - Vector3(-x, 2, 0)).norm(), 1e-9);
  EXPECT_LT((pieces[1].P1 - Vector3(x, 2, 0)).norm(), 1e-9);
  EXPECT_LT((pieces[1].P2 - Vector3(3, 2, 0)).norm(), 1e-9);
  // The visible ends meet the cube's silhouette in the image.
  EXPECT_NEAR(pieces[0].p2.x(), 320 - 500 * 0.5 / 4.5, 1e-6);
  EXPECT_NEAR(pieces[1].p1.x(), 320 + 500 * 0.5 / 4.5, 1e-6);

  // The same line in front of the cube is visible whole.
  const SiteModel front = CubeWithLine(Vector3(-1, -2, 0), Vector3(1, -2, 0));
  int count = 0;
  for (const VisibleEdge& v : VisibleEdges(front, DefaultSyntheticCamera(), pose)) {
    if (v.edge_id != *front.EdgeByPoints(8, 9)) continue;
    ++count;
    EXPECT_LT((v.P1 - Vector3(-1, -2, 0)).norm(), 1e-9);
    EXPECT_LT((v.P2 - Vector3(1, -2, 0)).norm(), 1e-9);
  }
  EXPECT_EQ(count, 1);
}

SiteModel FreeLine(const Vector3& a, const Vector3& b) {
  std::ostringstream text;
  text << "V1\n2\n" << a.x() << " " << a.y() << " " << a.z() << "\n" << b.x() << " " << b.y() << " " << b.z()
       << "\n1\n0 1\n0\n0\n";
  return LoadCaoFromFiles({{"line.cao", text.str()}}, "line.cao");
}

TEST(Visibility, NearPlaneClipping) {
  const SiteModel m = FreeLine(Vector3(0.1, 0.2, -1), Vector3(0.1, 0.2, 3));
  VisibilityOptions options;
  options.image_margin_px = 1e9;  // test the near plane alone
  for (double near : {0.05, 0.5}) {
    options.near_plane = near;
    const auto v = VisibleEdges(m, DefaultSyntheticCamera(), Rigid3(), options);
    ASSERT_EQ(v.size(), 1u);
    EXPECT_NEAR(v[0].P1.z(), near, 1e-12);
    EXPECT_NEAR(v[0].P1.x(), 0.1, 1e-12);
    EXPECT_LT((v[0].P2 - Vector3(0.1, 0.2, 3)).norm(), 1e-12);
  }
  // Reversed direction: the clipped end is P2, pieces follow v1 -> v2.
  const SiteModel r = FreeLine(Vector3(0.1, 0.2, 3), Vector3(0.1, 0.2, -1));
  const auto v = VisibleEdges(r, DefaultSyntheticCamera(), Rigid3(), options);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NEAR(v[0].P2.z(), 0.5, 1e-12);
}

TEST(Visibility, ImageClippingWithMargin) {
  // At depth 2, u = 250 x + 320: the image [0, 640] spans x in [-1.28, 1.28].
  const SiteModel m = FreeLine(Vector3(-10, 0, 2), Vector3(10, 0, 2));
  auto v = VisibleEdges(m, DefaultSyntheticCamera(), Rigid3());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NEAR(v[0].P1.x(), -1.28, 1e-12);
  EXPECT_NEAR(v[0].P2.x(), 1.28, 1e-12);
  EXPECT_NEAR(v[0].p1.x(), 0, 1e-9);
  EXPECT_NEAR(v[0].p2.x(), 640, 1e-9);
  VisibilityOptions options;
  options.image_margin_px = 10;
  v = VisibleEdges(m, DefaultSyntheticCamera(), Rigid3(), options);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NEAR(v[0].P1.x(), -1.32, 1e-12);
  EXPECT_NEAR(v[0].p2.x(), 650, 1e-9);
  // Entirely outside the image (above it): nothing.
  EXPECT_TRUE(VisibleEdges(FreeLine(Vector3(-1, -5, 2), Vector3(1, -5, 2)), DefaultSyntheticCamera(), Rigid3()).empty());
}

TEST(Visibility, FreeLineVisibleAndBehindCameraNot) {
  const SiteModel ahead = FreeLine(Vector3(-0.2, 0.1, 2), Vector3(0.3, -0.1, 3));
  const auto v = VisibleEdges(ahead, DefaultSyntheticCamera(), Rigid3());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].edge_id, 0);
  EXPECT_LT((v[0].P1 - Vector3(-0.2, 0.1, 2)).norm(), 1e-12);
  const SiteModel behind = FreeLine(Vector3(-0.2, 0.1, -2), Vector3(0.3, -0.1, -3));
  EXPECT_TRUE(VisibleEdges(behind, DefaultSyntheticCamera(), Rigid3()).empty());
  // The cube behind the camera: nothing either.
  const SiteModel cube = LoadCaoFromFiles({{"cube.cao", kCube}}, "cube.cao");
  EXPECT_TRUE(VisibleEdges(cube, DefaultSyntheticCamera(), LookAt(Vector3(0, -5, 0), Vector3(0, -10, 0))).empty());
  // Short pieces are dropped.
  VisibilityOptions options;
  options.min_length_px = 1e6;
  EXPECT_TRUE(VisibleEdges(ahead, DefaultSyntheticCamera(), Rigid3(), options).empty());
}

// Independent check: ray casting point by point against every face.
bool PointVisible(const SiteModel& m, const ModelEdge& e, const Vector3& X, const Camera& cam, const Rigid3& pose,
                  const VisibilityOptions& o) {
  const Vector3 Xc = pose * X;
  if (Xc.z() < o.near_plane || !cam.InImage(cam.ProjectIdeal(Xc), o.image_margin_px)) return false;
  const Vector3 eye = pose.Inverse().translation;
  if (!e.faces.empty()) {
    bool front = false;
    for (int f : e.faces) front |= m.faces[f].normal.dot(eye - m.vertices[m.faces[f].vertices[0]]) > 0;
    if (!front) return false;
  }
  for (size_t f = 0; f < m.faces.size(); ++f) {
    if (std::find(e.faces.begin(), e.faces.end(), static_cast<int>(f)) != e.faces.end()) continue;
    const ModelFace& face = m.faces[f];
    const Vector3 dir = X - eye;
    const double den = face.normal.dot(dir);
    if (std::abs(den) < 1e-15) continue;
    const double lambda = face.normal.dot(m.vertices[face.vertices[0]] - eye) / den;
    if (lambda <= 0 || lambda >= 1) continue;
    const Vector3 hit = eye + lambda * dir;
    // Inside the polygon: same side of every edge (faces here are convex).
    bool inside = true;
    for (size_t k = 0; k < face.vertices.size(); ++k) {
      const Vector3& a = m.vertices[face.vertices[k]];
      const Vector3& b = m.vertices[face.vertices[(k + 1) % face.vertices.size()]];
      if ((b - a).cross(hit - a).dot(face.normal) < 0) inside = false;
    }
    if (inside) return false;
  }
  return true;
}

TEST(Visibility, AgreesWithRayCastingOnRandomViews) {
  // Two cubes (one included twice, turned) and free lines crossing them.
  const std::map<std::string, std::string> files = {
      {"cube.cao", kCube},
      {"scene.cao",
       "V1\nload(\"cube.cao\")\nload(\"cube.cao\", t=[1.4; 0.6; 0.3], tu=[0; 0; 30 deg])\n4\n"
       "-2 0.2 0.1\n3 1.0 0.4\n0.7 -2 -0.2\n0.8 2.5 0.6\n2\n0 1\n2 3\n0\n0\n"}};
  const SiteModel m = LoadCaoFromFiles(files, "scene.cao");
  ASSERT_EQ(m.edges.size(), 26u);
  const Camera cam = DefaultSyntheticCamera();
  VisibilityOptions o;
  o.min_length_px = 0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0, mismatches = 0, partial = 0;
  for (int view = 0; view < 60; ++view) {
    const Vector3 eye = Vector3(u(rng), u(rng), 0.6 * u(rng)).normalized() * (3 + 2 * std::abs(u(rng)));
    const Rigid3 pose = LookAt(eye, Vector3(0.7 + 0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng)));
    const auto visible = VisibleEdges(m, cam, pose, o);
    for (const ModelEdge& e : m.edges) {
      const Vector3& A = m.vertices[e.v1];
      const Vector3 D = m.vertices[e.v2] - A;
      std::vector<std::pair<double, double>> pieces;
      for (const VisibleEdge& v : visible) {
        if (v.edge_id == e.id) pieces.push_back({(v.P1 - A).dot(D) / D.squaredNorm(), (v.P2 - A).dot(D) / D.squaredNorm()});
      }
      partial += pieces.size() > 1 || (pieces.size() == 1 && (pieces[0].second - pieces[0].first) < 0.999);
      for (int k = 0; k < 200; ++k) {
        const double s = (k + 0.5) / 200;
        bool in_piece = false, near_boundary = false;
        for (const auto& [a, b] : pieces) {
          in_piece |= s >= a && s <= b;
          near_boundary |= std::abs(s - a) < 1e-6 || std::abs(s - b) < 1e-6;
        }
        if (near_boundary) continue;
        ++checked;
        if (in_piece != PointVisible(m, e, A + s * D, cam, pose, o)) ++mismatches;
      }
    }
  }
  EXPECT_EQ(mismatches, 0) << "of " << checked;
  EXPECT_GT(partial, 20);  // the views do exercise partial occlusion
}

}  // namespace
}  // namespace ulysse
