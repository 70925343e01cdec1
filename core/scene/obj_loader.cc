// Wavefront .obj loader. Reads `v` and `f` (v, v/vt, v/vt/vn, v//vn, negative
// = relative indices, polygons of any size) and `l` polylines (free edges);
// vn, vt, vp, o, g, s, usemtl, mtllib are ignored; another statement is
// ignored with a warning. '#' starts a comment.
//
// Every face polygon is a model face (triangles kept as faces so visibility
// and occlusion work on the true surface). A polygon side is an edge when it
// bounds one face (boundary), more than two (non-manifold), or two faces whose
// normals differ by more than the crease angle; so the diagonals of coplanar
// triangles are not edges. Edge ids follow the order sides are first met.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/base/error.h"
#include "core/scene/model_builder.h"
#include "core/scene/model_loader.h"
#include "core/scene/text_util.h"

namespace ulysse {
namespace {

using scene::ParseFiniteDouble;
using scene::ParseInteger;
using scene::Tokenize;

struct Side {
  int a = 0, b = 0;  // in the order the first face walks it
  std::vector<std::pair<int, bool>> faces;  // (face, walked a->b)
};

int VertexIndex(const std::string& token, int count, const std::string& name, int line) {
  const std::string v = token.substr(0, token.find('/'));
  const auto i = ParseInteger(v);
  if (!i || *i == 0) {
    throw ErrorAt(name, line, "expected a vertex index (1-based, or negative relative), got '" + token + "'");
  }
  const long long index = *i > 0 ? *i - 1 : count + *i;
  if (index < 0 || index >= count) {
    throw ErrorAt(name, line, "vertex index " + v + " out of range (" + std::to_string(count) +
                                  " vertices defined so far)");
  }
  return static_cast<int>(index);
}

}  // namespace

SiteModel LoadObjFromString(const std::string& text, const std::string& name, const ObjOptions& options) {
  if (!(options.crease_angle_deg >= 0 && options.crease_angle_deg <= 180)) {
    throw Error(name + ": crease_angle_deg must be in [0, 180], got " + std::to_string(options.crease_angle_deg));
  }
  SiteModel model;
  model.name = std::filesystem::path(name).filename().string();
  scene::ModelBuilder builder(&model);
  std::vector<std::vector<int>> polylines;
  std::vector<int> polyline_lines;
  static const std::set<std::string> kIgnored = {"vn", "vt", "vp", "o", "g", "s", "usemtl", "mtllib"};

  int last_line = 1;
  for (const scene::TextLine& l : scene::SplitLines(text, '#', &last_line)) {
    const auto tok = Tokenize(l.text);
    const std::string& key = tok[0];
    const int count = static_cast<int>(model.vertices.size());
    if (key == "v") {
      if (tok.size() < 4 || tok.size() > 5) {
        throw ErrorAt(name, l.number, "expected 3 coordinates (and an optional w) for vertex " +
                                          std::to_string(count + 1));
      }
      double xyzw[4] = {0, 0, 0, 1};
      for (size_t c = 1; c < tok.size(); ++c) {
        const auto v = ParseFiniteDouble(tok[c]);
        if (!v) throw ErrorAt(name, l.number, "expected a finite coordinate, got '" + tok[c] + "'");
        xyzw[c - 1] = *v;
      }
      if (xyzw[3] == 0) throw ErrorAt(name, l.number, "vertex w must not be 0");
      model.vertices.push_back(Vector3(xyzw[0], xyzw[1], xyzw[2]) / xyzw[3]);
    } else if (key == "f") {
      std::vector<int> polygon;
      for (size_t k = 1; k < tok.size(); ++k) polygon.push_back(VertexIndex(tok[k], count, name, l.number));
      builder.AddFace(std::move(polygon), name, l.number, "face " + std::to_string(model.faces.size() + 1));
    } else if (key == "l") {
      std::vector<int> polyline;
      for (size_t k = 1; k < tok.size(); ++k) polyline.push_back(VertexIndex(tok[k], count, name, l.number));
      if (polyline.size() < 2) throw ErrorAt(name, l.number, "expected at least 2 vertex indices for a line");
      for (size_t k = 1; k < polyline.size(); ++k) {
        if (polyline[k] == polyline[k - 1]) throw ErrorAt(name, l.number, "line repeats a vertex");
      }
      polylines.push_back(std::move(polyline));
    } else if (!kIgnored.count(key)) {
      model.warnings.push_back(name + ":" + std::to_string(l.number) + ": unsupported statement '" + key +
                               "' ignored");
    }
  }
  if (model.faces.empty() && polylines.empty()) {
    throw ErrorAt(name, last_line, "no faces or lines defined");
  }

  // Sides of all faces, in the order first met (deterministic ids).
  std::vector<Side> sides;
  std::map<std::pair<int, int>, int> side_of_pair;
  for (int f = 0; f < static_cast<int>(model.faces.size()); ++f) {
    const std::vector<int>& poly = model.faces[f].vertices;
    for (size_t k = 0; k < poly.size(); ++k) {
      const int a = poly[k], b = poly[(k + 1) % poly.size()];
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      auto [it, inserted] = side_of_pair.emplace(key, static_cast<int>(sides.size()));
      if (inserted) sides.push_back({a, b, {}});
      Side& s = sides[it->second];
      s.faces.push_back({f, s.a == a});
    }
  }
  const double cos_crease = std::cos(Deg2Rad(options.crease_angle_deg));
  for (const Side& s : sides) {
    bool is_edge = s.faces.size() != 2;
    if (!is_edge) {
      const Vector3& n1 = model.faces[s.faces[0].first].normal;
      Vector3 n2 = model.faces[s.faces[1].first].normal;
      // Consistently wound neighbours walk their common side in opposite
      // directions; if not, one of them is flipped.
      if (s.faces[0].second == s.faces[1].second) n2 = -n2;
      is_edge = n1.dot(n2) < cos_crease;
    }
    if (!is_edge) continue;
    for (const auto& [f, forward] : s.faces) builder.AddEdge(s.a, s.b, f);
  }
  for (const std::vector<int>& polyline : polylines) {
    for (size_t k = 1; k < polyline.size(); ++k) {
      const std::pair<int, int> key(std::min(polyline[k - 1], polyline[k]), std::max(polyline[k - 1], polyline[k]));
      // A declared line that is a face side keeps that side's faces.
      auto it = side_of_pair.find(key);
      if (it == side_of_pair.end()) {
        builder.AddEdge(polyline[k - 1], polyline[k]);
      } else {
        for (const auto& [f, forward] : sides[it->second].faces) builder.AddEdge(polyline[k - 1], polyline[k], f);
      }
    }
  }
  return model;
}

SiteModel LoadObj(const std::filesystem::path& path, const ObjOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return LoadObjFromString(ss.str(), path.string(), options);
}

}  // namespace ulysse
