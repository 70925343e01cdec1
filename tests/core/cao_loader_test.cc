#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "core/base/error.h"
#include "core/scene/model_loader.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string Fixture(const std::string& name) {
  return std::string(ULYSSE_DATA_DIR) + "/../tests/data/models/" + name;
}

// A scratch directory for the malformed files, one per test.
class CaoFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ulysse_cao_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }
  // The Error message of loading `text` as `name` (fails the test if it loads).
  std::string ErrorOf(const std::string& text, const std::string& name = "bad.cao") {
    const fs::path p = Write(name, text);
    try {
      LoadCao(p);
    } catch (const Error& e) {
      return e.what();
    }
    ADD_FAILURE() << "loaded without error:\n" << text;
    return "";
  }
  fs::path dir_;
};

void ExpectNear(const Vector3& a, const Vector3& b) { EXPECT_LT((a - b).norm(), 1e-12) << a.transpose() << " vs " << b.transpose(); }

TEST(CaoLoader, BoxHasEightPointsTwelveEdgesSixFaces) {
  const SiteModel m = LoadCao(Fixture("box.cao"));
  EXPECT_EQ(m.name, "box.cao");
  ASSERT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.edges.size(), 12u);
  ASSERT_EQ(m.faces.size(), 6u);
  EXPECT_TRUE(m.warnings.empty());
  ExpectNear(m.vertices[2], Vector3(0.165, 0, -0.08));
  for (size_t i = 0; i < m.edges.size(); ++i) {
    EXPECT_EQ(m.edges[i].id, static_cast<int>(i));
    EXPECT_EQ(m.edges[i].faces.size(), 2u) << "edge " << i;
  }
  // Face "4 0 1 2 3" lies in y = 0: its outward normal is -y.
  EXPECT_LT((m.faces[0].normal - Vector3(0, -1, 0)).norm(), 1e-12);
  // Every normal points away from the box centre, and is unit.
  const Vector3 centre(0.0825, 0.034, -0.04);
  for (const ModelFace& f : m.faces) {
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    EXPECT_GT(f.normal.dot(m.vertices[f.vertices[0]] - centre), 0);
  }
  // Edges by their .cao point pair, either order; diagonals are not edges.
  ASSERT_TRUE(m.EdgeByPoints(0, 1).has_value());
  EXPECT_EQ(m.EdgeByPoints(0, 1), m.EdgeByPoints(1, 0));
  EXPECT_EQ(m.EdgeByPoints(0, 1), 0);  // the first side of the first face
  EXPECT_FALSE(m.EdgeByPoints(0, 2).has_value());
  EXPECT_FALSE(m.EdgeByPoints(0, 5).has_value());
  const ModelEdge& e = m.edges[*m.EdgeByPoints(4, 5)];
  EXPECT_THAT(e.faces, ::testing::UnorderedElementsAre(2, 4));
}

TEST(CaoLoader, FacesFromLinesAndFreeLines) {
  const SiteModel m = LoadCao(Fixture("unit_square.cao"));
  ASSERT_EQ(m.vertices.size(), 5u);
  ASSERT_EQ(m.faces.size(), 1u);
  ASSERT_EQ(m.edges.size(), 5u);  // the 4 declared sides are the face's sides: one edge each
  EXPECT_EQ(m.faces[0].vertices, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_LT((m.faces[0].normal - Vector3(0, 0, 1)).norm(), 1e-12);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(m.edges[i].faces, std::vector<int>{0}) << "edge " << i;
  }
  const auto free_line = m.EdgeByPoints(4, 0);
  ASSERT_TRUE(free_line.has_value());
  EXPECT_EQ(*free_line, 4);
  EXPECT_TRUE(m.edges[4].faces.empty());
}

TEST(CaoLoader, IncludesWithTransformsInDegreesAndRadiansAndNesting) {
  const SiteModel m = LoadCao(Fixture("assembly.cao"));
  // Main file's point first, then each load(...) in order, depth first.
  ASSERT_EQ(m.vertices.size(), 9u);
  ExpectNear(m.vertices[0], Vector3(5, 5, 5));
  // tu = 90 deg about z, t = (1, 2, 3): x -> y.
  ExpectNear(m.vertices[1], Vector3(1, 2, 3));
  ExpectNear(m.vertices[2], Vector3(1, 3, 3));
  // tu = pi/2 rad about y: x -> -z.
  ExpectNear(m.vertices[3], Vector3(0, 0, 0));
  ExpectNear(m.vertices[4], Vector3(0, 0, -1));
  // nested.cao at t = (10, 0, 0): its own points, then its include
  // (sub/point_pair.cao relative to parts/) turned 90 deg about x: z -> -y.
  ExpectNear(m.vertices[5], Vector3(10, 0, 0));
  ExpectNear(m.vertices[6], Vector3(10, 1, 0));
  ExpectNear(m.vertices[7], Vector3(10, 0, 0));
  ExpectNear(m.vertices[8], Vector3(10, -1, 0));
  ASSERT_EQ(m.edges.size(), 4u);
  EXPECT_EQ(m.EdgeByPoints(1, 2), 0);
  EXPECT_EQ(m.EdgeByPoints(3, 4), 1);
  EXPECT_EQ(m.EdgeByPoints(5, 6), 2);
  EXPECT_EQ(m.EdgeByPoints(7, 8), 3);
}

TEST(CaoLoader, CylindersAndCirclesAreWarnings) {
  const SiteModel m = LoadCao(Fixture("cylinder.cao"));
  EXPECT_EQ(m.faces.size(), 1u);
  ASSERT_EQ(m.warnings.size(), 3u);
  EXPECT_THAT(m.warnings[0], HasSubstr("cylinder.cao:13: cylinder 0 of 1"));
  EXPECT_THAT(m.warnings[0], HasSubstr("not supported"));
  EXPECT_THAT(m.warnings[1], HasSubstr("cylinder.cao:15: circle 0 of 2 (radius 0.5"));
  EXPECT_THAT(m.warnings[2], HasSubstr("cylinder.cao:16: circle 1 of 2 (radius 0.25"));
}

TEST(CaoLoader, FromMemoryResolvesIncludesRelativeToTheIncludingFile) {
  const std::map<std::string, std::string> files = {
      {"site/main.cao", "V1\nload(\"parts/a.cao\", t=[0; 0; 1])\n1\n0 0 0\n0\n0\n0\n"},
      {"site/parts/a.cao", "V1\nload(\"../common/b.cao\", t=[1; 0; 0])\n1\n0 0 0\n0\n0\n0\n"},
      {"site/common/b.cao", "V1\n2\n0 0 0\n0 1 0\n1\n0 1\n0\n0\n"},
  };
  const SiteModel m = LoadCaoFromFiles(files, "site/main.cao");
  ASSERT_EQ(m.vertices.size(), 4u);
  ExpectNear(m.vertices[1], Vector3(0, 0, 1));
  ExpectNear(m.vertices[2], Vector3(1, 0, 1));
  ExpectNear(m.vertices[3], Vector3(1, 1, 1));
  ASSERT_EQ(m.edges.size(), 1u);
  EXPECT_EQ(m.edges[0].v1, 2);
  EXPECT_EQ(m.edges[0].v2, 3);
  EXPECT_THROW(LoadCaoFromFiles(files, "site/missing.cao"), Error);
}

TEST(CaoLoader, SameFileIncludedTwiceIsNotACycle) {
  const std::map<std::string, std::string> files = {
      {"m.cao", "V1\nload(\"p.cao\")\nload(\"p.cao\", t=[0; 0; 2])\n0\n0\n0\n0\n"},
      {"p.cao", "V1\n2\n0 0 0\n1 0 0\n1\n0 1\n0\n0\n"},
  };
  const SiteModel m = LoadCaoFromFiles(files, "m.cao");
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.edges.size(), 2u);
  ExpectNear(m.vertices[3], Vector3(1, 0, 2));
}

TEST(CaoLoader, FileMayEndRightAfterItsLoadLinesOrBetweenSections) {
  // Newer ViSP writes an assembly file as its load(...) lines only.
  const std::map<std::string, std::string> files = {
      {"m.cao", "V1\nload(\"p.cao\")\nload(\"q.cao\", t=[0; 0; 2])\n"},
      {"p.cao", "V1\n2\n0 0 0\n1 0 0\n1\n0 1\n"},          // ends after its lines
      {"q.cao", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 2\n"},  // after its faces
  };
  const SiteModel m = LoadCaoFromFiles(files, "m.cao");
  ASSERT_EQ(m.vertices.size(), 5u);
  EXPECT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.edges.size(), 4u);  // p's free line and q's triangle
  ExpectNear(m.vertices[4], Vector3(0, 1, 2));
  // Without includes a file still needs points.
  EXPECT_THROW(LoadCaoFromFiles({{"e.cao", "V1\n# nothing\n"}}, "e.cao"), Error);
}

TEST(SiteModelLoader, DispatchesByExtension) {
  EXPECT_EQ(LoadSiteModel(Fixture("box.cao")).faces.size(), 6u);
  try {
    LoadSiteModel("site.stl");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("site.stl: unknown model format '.stl' (expected .cao or .obj)"));
  }
  EXPECT_THROW(LoadCao("/nonexistent/x.cao"), Error);
}

TEST_F(CaoFiles, NonPlanarFaceIsAWarning) {
  const fs::path p = Write("np.cao", "V1\n4\n0 0 0\n1 0 0\n1 1 0.2\n0 1 0\n0\n0\n1\n4 0 1 2 3\n");
  const SiteModel m = LoadCao(p);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_THAT(m.warnings[0], HasSubstr("np.cao:10: face 0 of 1 (from points) is not planar"));
}

TEST_F(CaoFiles, UppercaseExtension) {
  const fs::path p = Write("BOX.CAO", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 2\n");
  EXPECT_EQ(LoadSiteModel(p).edges.size(), 3u);
}

TEST_F(CaoFiles, CommentsEverywhereAndParameters) {
  const fs::path p = Write("c.cao",
                           "# leading comment\n\nV1 # header\n  # indented comment\n3 # n\n"
                           "0 0 0 # a\n1 0 0\n0 1 0\n# lines\n1\n0 1 name=\"a # b\" useLod=true\n"
                           "0\n1\n3 0 1 2 name=tri minPolygonAreaThreshold=10 # done\n# end\n");
  const SiteModel m = LoadCao(p);
  EXPECT_EQ(m.vertices.size(), 3u);
  EXPECT_EQ(m.edges.size(), 3u);
  EXPECT_EQ(m.edges[0].faces, std::vector<int>{0});
}

// Malformed files: each error names the file, the line and what was expected.
TEST_F(CaoFiles, BadHeader) {
  EXPECT_THAT(ErrorOf("V2\n0\n"), HasSubstr("bad.cao:1: unsupported .cao version 'V2', expected 'V1'"));
  EXPECT_THAT(ErrorOf("\n# c\n8\n"), HasSubstr("bad.cao:3: expected header 'V1', got '8'"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("bad.cao:1: empty file, expected header 'V1'"));
}

TEST_F(CaoFiles, PointWithTwoCoordinates) {
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0\n0 1 0\n0\n0\n0\n"),
              HasSubstr("bad.cao:4: expected 3 coordinates for point 1 of 3"));
}

TEST_F(CaoFiles, NanCoordinate) {
  EXPECT_THAT(ErrorOf("V1\n3\n0 nan 0\n1 0 0\n0 1 0\n0\n0\n0\n"),
              HasSubstr("bad.cao:3: expected 3 coordinates for point 0 of 3, got 'nan'"));
}

TEST_F(CaoFiles, ExtraTokenAfterPoint) {
  EXPECT_THAT(ErrorOf("V1\n1\n0 0 0 7\n0\n0\n0\n"),
              HasSubstr("bad.cao:3: unexpected '7' after point 0 of 1 (expected 3 coordinates)"));
}

TEST_F(CaoFiles, TruncatedPoints) {
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0 0\n"), HasSubstr("bad.cao:4: unexpected end of file, expected point 2 of 3"));
}

TEST_F(CaoFiles, MissingCount) {
  EXPECT_THAT(ErrorOf("V1\n1\n0 0 0\n1\n# no more\n"),
              HasSubstr("bad.cao:5: unexpected end of file, expected line 0 of 1"));
  EXPECT_THAT(ErrorOf("V1\n1\n0 0 0\nlines\n"), HasSubstr("bad.cao:4: expected the number of lines, got 'lines'"));
  EXPECT_THAT(ErrorOf("V1\nmany\n"), HasSubstr("bad.cao:2: expected the number of points, got 'many'"));
  EXPECT_THAT(ErrorOf("V1\n-2\n"), HasSubstr("bad.cao:2: the number of points must be in [0, 1e8], got -2"));
}

TEST_F(CaoFiles, LineIndexOutOfRange) {
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0 0\n0 1 0\n1\n0 5\n0\n0\n"),
              HasSubstr("bad.cao:7: line 0 of 1: point index 5 out of range [0, 3)"));
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0 0\n0 1 0\n1\n1 1\n0\n0\n"),
              HasSubstr("bad.cao:7: line 0 of 1: both ends are point 1"));
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0 0\n0 1 0\n1\n0 1 x\n0\n0\n"),
              HasSubstr("bad.cao:7: unexpected 'x' after line 0 of 1"));
}

TEST_F(CaoFiles, FaceWithMissingIndices) {
  EXPECT_THAT(ErrorOf("V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2\n"),
              HasSubstr("bad.cao:10: expected 4 point indices for face 0 of 1 (from points), got 3"));
  EXPECT_THAT(ErrorOf("V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2 -1\n"),
              HasSubstr("bad.cao:10: face 0 of 1 (from points): point index -1 out of range [0, 4)"));
}

TEST_F(CaoFiles, DegenerateFaces) {
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0 0\n2 0 0\n0\n0\n1\n3 0 1 2\n"),
              HasSubstr("bad.cao:9: face 0 of 1 (from points): degenerate face (zero area)"));
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0 0\n2 0 0\n0\n0\n1\n2 0 1\n"),
              HasSubstr("bad.cao:9: face 0 of 1 (from points): a face needs at least 3 points, got 2"));
  EXPECT_THAT(ErrorOf("V1\n3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n4 0 1 0 2\n"),
              HasSubstr("bad.cao:9: face 0 of 1 (from points): point 0 appears twice"));
}

TEST_F(CaoFiles, FaceFromLinesNotClosed) {
  EXPECT_THAT(ErrorOf("V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3\n0 1\n1 2\n2 3\n1\n3 0 1 2\n0\n"),
              HasSubstr("bad.cao:12: face 0 of 1 (from lines): its lines do not form a closed polygon"));
  EXPECT_THAT(ErrorOf("V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3\n0 1\n1 2\n2 3\n1\n3 0 1 3\n0\n"),
              HasSubstr("bad.cao:12: face 0 of 1 (from lines): line index 3 out of range [0, 3)"));
}

TEST_F(CaoFiles, BadLoadStatements) {
  EXPECT_THAT(ErrorOf("V1\nload(\"p.cao\", tu=[0; 0; 90 grad])\n0\n0\n0\n0\n"),
              HasSubstr("bad.cao:2: expected load(\"file.cao\", t=[x; y; z], tu=[a; b; c]): bad value '90 grad' in tu"));
  EXPECT_THAT(ErrorOf("V1\nload(\"p.cao\", t=[0; 0])\n0\n0\n0\n0\n"),
              HasSubstr("bad.cao:2: expected load(\"file.cao\", t=[x; y; z], tu=[a; b; c]): t needs 3 values"));
  EXPECT_THAT(ErrorOf("V1\nload(p.cao)\n0\n0\n0\n0\n"), HasSubstr("bad.cao:2: expected load("));
  EXPECT_THAT(ErrorOf("V1\nload(\"p.cao\", r=[0; 0; 0])\n0\n0\n0\n0\n"),
              HasSubstr("unknown parameter 'r' (expected t or tu)"));
  EXPECT_THAT(ErrorOf("V1\nload(\"missing.cao\")\n0\n0\n0\n0\n"),
              HasSubstr("bad.cao:2: cannot open included file 'missing.cao'"));
}

TEST_F(CaoFiles, IncludeCycle) {
  Write("b.cao", "V1\nload(\"a.cao\")\n0\n0\n0\n0\n");
  const std::string e = ErrorOf("V1\nload(\"b.cao\")\n0\n0\n0\n0\n", "a.cao");
  EXPECT_THAT(e, HasSubstr("b.cao:2: include cycle:"));
  EXPECT_THAT(e, HasSubstr("(included from "));
  // Through the memory source as well.
  const std::map<std::string, std::string> files = {{"x.cao", "V1\nload(\"./x.cao\")\n0\n0\n0\n0\n"}};
  EXPECT_THROW(LoadCaoFromFiles(files, "x.cao"), Error);
}

TEST_F(CaoFiles, ErrorInsideAnIncludedFileNamesBoth) {
  Write("parts/p.cao", "V1\n1\n0 0\n0\n0\n0\n");
  const std::string e = ErrorOf("V1\n\nload(\"parts/p.cao\")\n0\n0\n0\n0\n", "main.cao");
  EXPECT_THAT(e, HasSubstr("p.cao:3: expected 3 coordinates for point 0 of 1"));
  EXPECT_THAT(e, HasSubstr("main.cao:3)"));
}

TEST_F(CaoFiles, NoPointsAndContentAfterCircles) {
  EXPECT_THAT(ErrorOf("V1\n0\n0\n0\n0\n"), HasSubstr("bad.cao:2: no points defined"));
  EXPECT_THAT(ErrorOf("V1\n1\n0 0 0\n0\n0\n0\n0\n0\n42\n"),
              HasSubstr("bad.cao:9: unexpected content after the circles: '42'"));
  EXPECT_THAT(ErrorOf("V1\n2\n0 0 0\n0 0 1\n0\n0\n0\n1\n0 1\n"),
              HasSubstr("bad.cao:9: expected 2 point indices and a radius for cylinder 0 of 1"));
  EXPECT_THAT(ErrorOf("V1\n2\n0 0 0\n0 0 1\n0\n0\n0\n0\n1\n0.5 0 1 7\n"),
              HasSubstr("bad.cao:10: circle 0 of 1: point index 7 out of range [0, 2)"));
}

}  // namespace
}  // namespace ulysse
