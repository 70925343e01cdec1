#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "core/base/error.h"
#include "core/scene/model_loader.h"

namespace ulysse {
namespace {

using ::testing::HasSubstr;

std::string Fixture(const std::string& name) {
  return std::string(ULYSSE_DATA_DIR) + "/../tests/data/models/" + name;
}

std::string ErrorOf(const std::string& text) {
  try {
    LoadObjFromString(text, "bad.obj");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded without error:\n" << text;
  return "";
}

TEST(ObjLoader, CubeOfTwelveTrianglesHasTwelveEdges) {
  const SiteModel m = LoadObj(Fixture("cube_tris.obj"));
  EXPECT_EQ(m.name, "cube_tris.obj");
  ASSERT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.faces.size(), 12u);  // triangles stay faces
  ASSERT_EQ(m.edges.size(), 12u);  // the 6 diagonals are not edges
  EXPECT_TRUE(m.warnings.empty());
  const Vector3 centre(0.5, 0.5, 0.5);
  for (const ModelFace& f : m.faces) EXPECT_GT(f.normal.dot(m.vertices[f.vertices[0]] - centre), 0);
  for (const ModelEdge& e : m.edges) {
    EXPECT_NEAR((m.vertices[e.v1] - m.vertices[e.v2]).norm(), 1.0, 1e-12) << "edge " << e.id;
    EXPECT_EQ(e.faces.size(), 2u);
    EXPECT_NEAR(m.faces[e.faces[0]].normal.dot(m.faces[e.faces[1]].normal), 0.0, 1e-12);
  }
  EXPECT_FALSE(m.EdgeByPoints(0, 2).has_value());  // bottom diagonal
  EXPECT_TRUE(m.EdgeByPoints(0, 1).has_value());
  // By extension, case-insensitively, through LoadSiteModel.
  EXPECT_EQ(LoadSiteModel(Fixture("cube_tris.obj")).edges.size(), 12u);
}

TEST(ObjLoader, CubeOfQuads) {
  const SiteModel m = LoadObjFromString(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n",
      "quads.obj");
  EXPECT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(m.edges.size(), 12u);
}

TEST(ObjLoader, FlatQuadKeepsOnlyItsBoundary) {
  const SiteModel two = LoadObjFromString("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n", "q.obj");
  EXPECT_EQ(two.faces.size(), 2u);
  ASSERT_EQ(two.edges.size(), 4u);
  EXPECT_FALSE(two.EdgeByPoints(0, 2).has_value());
  for (const ModelEdge& e : two.edges) EXPECT_EQ(e.faces.size(), 1u);

  // A 3 x 3 grid of vertices, 8 triangles: only the 8 boundary segments are
  // edges (collinear boundary pieces are not merged), none inside.
  std::string grid;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) grid += "v " + std::to_string(i) + " " + std::to_string(j) + " 0\n";
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      const int a = 1 + i + 3 * j, b = a + 1, c = a + 4, d = a + 3;
      grid += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + "\n";
      grid += "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(d) + "\n";
    }
  }
  const SiteModel g = LoadObjFromString(grid, "grid.obj");
  EXPECT_EQ(g.faces.size(), 8u);
  ASSERT_EQ(g.edges.size(), 8u);
  for (const ModelEdge& e : g.edges) {
    const Vector3 mid = 0.5 * (g.vertices[e.v1] + g.vertices[e.v2]);
    EXPECT_TRUE(mid.x() == 0 || mid.x() == 2 || mid.y() == 0 || mid.y() == 2) << mid.transpose();
  }
}

TEST(ObjLoader, CreaseAngleThreshold) {
  // Two triangles hinged on the x axis, 20 degrees apart.
  const double a = Deg2Rad(20);
  const std::string hinge = "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 " + std::to_string(-std::cos(a)) + " " +
                            std::to_string(std::sin(a)) + "\nf 1 2 3\nf 2 1 4\n";
  EXPECT_EQ(LoadObjFromString(hinge, "h.obj").edges.size(), 4u);  // boundary only
  ObjOptions fine;
  fine.crease_angle_deg = 10;
  const SiteModel sharp = LoadObjFromString(hinge, "h.obj", fine);
  ASSERT_EQ(sharp.edges.size(), 5u);
  EXPECT_EQ(sharp.edges[*sharp.EdgeByPoints(0, 1)].faces.size(), 2u);
  // An inconsistently wound neighbour is not taken for a 160 degree crease.
  const std::string flipped = "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nf 1 2 3\nf 1 2 4\n";
  EXPECT_EQ(LoadObjFromString(flipped, "f.obj").edges.size(), 4u);
}

TEST(ObjLoader, NegativeIndicesLinesAndIgnoredStatements) {
  const SiteModel m = LoadObjFromString(
      "# comment\nv 0 0 0\nv 1 0 0 1\nv 0 1 0 # trailing\nvn 0 0 1\nvt 0 0\ns 1\no x\ng y\nusemtl m\n"
      "f -3//1 -2//1 -1//1\nv 0 0 5\nl 1 4\nl 1 2\ncstype bezier\n",
      "m.obj");
  EXPECT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.faces[0].vertices, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(m.edges.size(), 4u);
  EXPECT_TRUE(m.edges[*m.EdgeByPoints(0, 3)].faces.empty());  // free line
  EXPECT_EQ(m.edges[*m.EdgeByPoints(0, 1)].faces.size(), 1u);  // declared line on a face side
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_THAT(m.warnings[0], HasSubstr("m.obj:15: unsupported statement 'cstype' ignored"));
}

TEST(ObjLoader, MalformedLines) {
  EXPECT_THAT(ErrorOf("v 0 0\n"), HasSubstr("bad.obj:1: expected 3 coordinates (and an optional w) for vertex 1"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 inf 0\n"), HasSubstr("bad.obj:2: expected a finite coordinate, got 'inf'"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
              HasSubstr("bad.obj:4: vertex index 4 out of range (3 vertices defined so far)"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 0 2\n"), HasSubstr("bad.obj:4: expected a vertex index"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x/2 2\n"), HasSubstr("bad.obj:4: expected a vertex index"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n"),
              HasSubstr("bad.obj:5: face 1: a face needs at least 3 points, got 2"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), HasSubstr("bad.obj:4: face 1: degenerate face (zero area)"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n"), HasSubstr("bad.obj:4: vertex index -4 out of range"));
  EXPECT_THAT(ErrorOf("v 0 0 0\n# nothing else\n"), HasSubstr("bad.obj:2: no faces or lines defined"));
  EXPECT_THAT(ErrorOf("v 0 0 0\nv 1 0 0\nl 1\n"), HasSubstr("bad.obj:3: expected at least 2 vertex indices"));
  EXPECT_THROW(LoadObj("/nonexistent/m.obj"), Error);
}

}  // namespace
}  // namespace ulysse
