// M2 (EstimateLinePose) speed for N = 10, 30, 100 matches, analytic against
// automatic derivatives (Google Benchmark), preceded by a printed noise sweep:
// 500 trials per noise level, N = 20 lines, from the truth perturbed by 3 deg
// and 0.2 m. Relative translation error = camera-centre error / mean distance
// from the camera to the edge midpoints.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "core/base/statistics.h"
#include "core/estimators/line_pose.h"
#include "core/estimators/synthetic_lines.h"

namespace ulysse {
namespace {

Rigid3 Perturb(const Rigid3& cam_from_world, double deg, double metres, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  const Vector3 axis = Vector3(g(rng), g(rng), g(rng)).normalized();
  const Vector3 dir = Vector3(g(rng), g(rng), g(rng)).normalized();
  return Rigid3(AxisAngle(axis, Deg2Rad(deg)), dir * metres) * cam_from_world;
}

SyntheticLineProblem Problem(std::mt19937& rng, int n, double noise) {
  SyntheticLineOptions o;
  o.num_lines = n;
  o.pixel_noise = noise;
  o.min_direction_angle_deg = n > 50 ? 1.0 : 5.0;
  return MakeSyntheticLineProblem(rng, o);
}

void BM_LinePose(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(7);
  const SyntheticLineProblem p = Problem(rng, n, 1.0);
  const Rigid3 start = Perturb(p.cam_from_world, 3.0, 0.2, rng);
  LinePoseOptions o;
  o.analytic_derivatives = state.range(1) != 0;
  int iterations = 0;
  for (auto _ : state) {
    const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, start, o);
    iterations = s.iterations;
    benchmark::DoNotOptimize(s.final_cost);
  }
  state.counters["lm_iterations"] = iterations;
  state.SetLabel(o.analytic_derivatives ? "analytic" : "autodiff");
}
BENCHMARK(BM_LinePose)
    ->ArgsProduct({{10, 30, 100}, {1, 0}})
    ->ArgNames({"N", "analytic"})
    ->Unit(benchmark::kMicrosecond);


void NoiseSweep() {
  std::printf("M2 noise sweep: N = 20 lines, 500 trials per level, start = truth moved by 3 deg "
              "and 0.2 m, default options (no robust loss, analytic)\n");
  std::printf("%8s | %9s %9s %9s | %9s %9s %9s | %8s | %9s\n", "noise px", "rot mean", "rot med",
              "rot p95", "trel mean", "trel med", "trel p95", "merit px", "converged");
  std::mt19937 rng(2024);
  for (double noise : {0.0, 0.25, 0.5, 1.0, 1.5, 2.0}) {
    std::vector<double> rot, trel, merit;
    int converged = 0;
    const int trials = 500;
    for (int t = 0; t < trials; ++t) {
      const SyntheticLineProblem p = Problem(rng, 20, noise);
      const Rigid3 start = Perturb(p.cam_from_world, 3.0, 0.2, rng);
      const LinePoseSummary s = EstimateLinePose(p.matches, p.camera, start);
      converged += s.converged;
      rot.push_back(RotationDistanceDeg(s.cam_from_world, p.cam_from_world));
      const Vector3 centre = p.cam_from_world.Inverse().translation;
      double depth = 0;
      for (const LineMatch& m : p.matches) depth += (0.5 * (m.P1 + m.P2) - centre).norm();
      depth /= p.matches.size();
      trel.push_back(PositionDistance(s.cam_from_world.Inverse(), p.cam_from_world.Inverse()) /
                     depth);
      merit.push_back(s.mean_error_px);
    }
    std::printf("%8.2f | %9.4f %9.4f %9.4f | %9.5f %9.5f %9.5f | %8.3f | %5d/%d\n", noise,
                Mean(rot), Percentile(rot, 0.5), Percentile(rot, 0.95), Mean(trel),
                Percentile(trel, 0.5), Percentile(trel, 0.95), Mean(merit), converged, trials);
  }
  std::printf("(rot in degrees; trel = camera-centre error / mean distance to the edges)\n\n");
}

}  // namespace
}  // namespace ulysse

int main(int argc, char** argv) {
  ulysse::NoiseSweep();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
