#include "sim/cao_writer.h"

#include <fstream>

#include "core/base/error.h"

namespace ulysse::sim {

void WriteCao(const SiteModel& model, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw Error(path.string() + ": cannot write");
  out.precision(17);
  out << "V1\n# " << (model.name.empty() ? "model" : model.name) << " (flattened by ulysse simulate)\n";
  out << "# 3D Points\n" << model.vertices.size() << "\n";
  for (const Vector3& v : model.vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
  int free_edges = 0;
  for (const ModelEdge& e : model.edges) free_edges += e.faces.empty() ? 1 : 0;
  out << "# 3D Lines\n" << free_edges << "\n";
  for (const ModelEdge& e : model.edges) {
    if (e.faces.empty()) out << e.v1 << " " << e.v2 << "\n";
  }
  out << "# Faces from 3D lines\n0\n# Faces from 3D points\n" << model.faces.size() << "\n";
  for (const ModelFace& f : model.faces) {
    out << f.vertices.size();
    for (int v : f.vertices) out << " " << v;
    out << "\n";
  }
  out << "# 3D cylinders\n0\n# 3D circles\n0\n";
  if (!out) throw Error(path.string() + ": write failed");
}

}  // namespace ulysse::sim
