// Cost of VisibleEdges per frame on a model of the size the tracker meets:
// a 4 x 4 grid of cubes (192 edges, 96 faces), seen at an angle so that cubes
// hide each other, from a ring of poses.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <string>

#include "core/scene/model_loader.h"
#include "core/scene/visibility.h"

namespace ulysse {
namespace {

const char* kCube =
    "V1\n8\n"
    "-0.5 -0.5 -0.5\n0.5 -0.5 -0.5\n-0.5 0.5 -0.5\n0.5 0.5 -0.5\n"
    "-0.5 -0.5 0.5\n0.5 -0.5 0.5\n-0.5 0.5 0.5\n0.5 0.5 0.5\n"
    "0\n0\n6\n4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n4 0 2 3 1\n4 4 5 7 6\n";

SiteModel Grid(int n) {
  std::string main = "V1\n";
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      main += "load(\"cube.cao\", t=[" + std::to_string(1.6 * i) + "; " + std::to_string(1.6 * j) + "; 0], tu=[0; 0; " +
              std::to_string(7 * (i + 2 * j)) + " deg])\n";
    }
  }
  main += "0\n0\n0\n0\n";
  return LoadCaoFromFiles({{"cube.cao", kCube}, {"grid.cao", main}}, "grid.cao");
}

Rigid3 LookAt(const Vector3& eye, const Vector3& target) {
  const Vector3 z = (target - eye).normalized();
  const Vector3 x = z.cross(Vector3(0, 0, 1)).normalized();
  const Vector3 y = z.cross(x);
  Matrix3 world_from_cam;
  world_from_cam << x, y, z;
  return Rigid3(world_from_cam.transpose(), -(world_from_cam.transpose() * eye));
}

void BM_VisibleEdgesGrid(benchmark::State& state) {
  const SiteModel model = Grid(4);
  Camera cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = cam.fy = 500;
  cam.cx = 320;
  cam.cy = 240;
  const Vector3 centre(2.4, 2.4, 0);
  std::vector<Rigid3> poses;
  for (int k = 0; k < 32; ++k) {
    const double a = 2 * M_PI * k / 32;
    poses.push_back(LookAt(centre + Vector3(9 * std::cos(a), 9 * std::sin(a), 3), centre));
  }
  size_t k = 0, pieces = 0;
  for (auto _ : state) {
    const auto visible = VisibleEdges(model, cam, poses[k++ % poses.size()]);
    pieces += visible.size();
    benchmark::DoNotOptimize(visible.data());
  }
  state.counters["edges"] = static_cast<double>(model.edges.size());
  state.counters["faces"] = static_cast<double>(model.faces.size());
  state.counters["pieces_per_frame"] = static_cast<double>(pieces) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_VisibleEdgesGrid)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ulysse

BENCHMARK_MAIN();
