// init.yaml: correspondences: [{edge: [i, j], segment: [u1, v1, u2, v2]}, ...]
#include "core/io/correspondence_io.h"

#include <cmath>
#include <fstream>

#include "core/base/error.h"
#include "core/io/yaml_util.h"

namespace ulysse {

std::vector<CorrespondenceLine> ReadCorrespondenceLines(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = io::LoadYamlFile(path);
  if (!root.IsMap()) throw io::ErrorAtNode(file, root, "expected a map with key 'correspondences'");
  const YAML::Node list = io::Require(file, root, "correspondences");
  if (!list.IsSequence()) {
    throw io::ErrorAtNode(file, list,
                          "'correspondences' must be a list of {edge: [i, j], segment: [u1, v1, u2, v2]}");
  }
  std::vector<CorrespondenceLine> result;
  for (const YAML::Node& entry : list) {
    if (!entry.IsMap()) {
      throw io::ErrorAtNode(file, entry, "expected {edge: [i, j], segment: [u1, v1, u2, v2]}");
    }
    const YAML::Node edge = io::Require(file, entry, "edge");
    if (!edge.IsSequence() || edge.size() != 2) {
      throw io::ErrorAtNode(file, edge, "'edge' must be two .cao point indices [i, j]");
    }
    CorrespondenceLine c;
    c.line = io::LineOf(entry);
    c.correspondence.point_i = io::ReadInt(file, edge[0], "edge");
    c.correspondence.point_j = io::ReadInt(file, edge[1], "edge");
    if (c.correspondence.point_i < 0 || c.correspondence.point_j < 0 ||
        c.correspondence.point_i == c.correspondence.point_j) {
      throw io::ErrorAtNode(file, edge, "'edge' must be two distinct non-negative point indices");
    }
    const std::vector<double> s =
        io::ReadFiniteDoubles(file, io::Require(file, entry, "segment"), "segment", 4);
    c.correspondence.s1 = Vector2(s[0], s[1]);
    c.correspondence.s2 = Vector2(s[2], s[3]);
    if ((c.correspondence.s1 - c.correspondence.s2).norm() == 0) {
      throw io::ErrorAtNode(file, entry["segment"], "'segment' has zero length");
    }
    result.push_back(c);
  }
  return result;
}

std::vector<Correspondence> ReadCorrespondences(const std::filesystem::path& path) {
  std::vector<Correspondence> result;
  for (const CorrespondenceLine& c : ReadCorrespondenceLines(path)) result.push_back(c.correspondence);
  return result;
}

void WriteCorrespondences(const std::vector<Correspondence>& correspondences,
                          const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw Error(path.string() + ": cannot write file");
  out << "# edge: two .cao point indices; segment: u1 v1 u2 v2, pixels of the first frame\n"
      << "correspondences:\n";
  if (correspondences.empty()) out << "  []\n";
  for (const Correspondence& c : correspondences) {
    if (!c.s1.allFinite() || !c.s2.allFinite()) {
      throw Error(path.string() + ": correspondence segments must be finite");
    }
    out << "  - {edge: [" << c.point_i << ", " << c.point_j << "], segment: ["
        << io::FormatDouble(c.s1.x()) << ", " << io::FormatDouble(c.s1.y()) << ", "
        << io::FormatDouble(c.s2.x()) << ", " << io::FormatDouble(c.s2.y()) << "]}\n";
  }
  if (!out) throw Error(path.string() + ": write failed");
}

}  // namespace ulysse
