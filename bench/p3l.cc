// M1 timings: SolveP3L on pre-generated noise-free problems, MakeP3LProblem,
// the degree-8 root finder alone. The counters give the mean number of real
// solutions and how often the true pose is among them (relative error < 1e-6).
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <vector>

#include "core/estimators/p3l.h"
#include "core/estimators/p3l_polynomial.h"
#include "core/estimators/synthetic_lines.h"

namespace ulysse {
namespace {

struct Problems {
  Camera camera;
  std::vector<std::array<LineMatch, 3>> matches;
  std::vector<P3LProblem> problems;
  std::vector<Rigid3> truth;
};

const Problems& GetProblems(double pixel_noise) {
  static std::map<double, Problems> cache;
  auto it = cache.find(pixel_noise);
  if (it != cache.end()) return it->second;
  Problems& p = cache[pixel_noise];
  std::mt19937 rng(7);
  SyntheticLineOptions o;
  o.pixel_noise = pixel_noise;
  for (int i = 0; i < 1000; ++i) {
    const SyntheticLineProblem s = MakeSyntheticLineProblem(rng, o);
    p.camera = s.camera;
    p.matches.push_back({s.matches[0], s.matches[1], s.matches[2]});
    p.problems.push_back(MakeP3LProblem(s.camera, p.matches.back()));
    p.truth.push_back(s.cam_from_world);
  }
  return p;
}

bool ContainsTruth(const std::vector<Rigid3>& solutions, const Rigid3& truth) {
  for (const Rigid3& s : solutions) {
    const double e_r = (s.RotationMatrix() - truth.RotationMatrix()).norm() / 3;
    const double e_t = (s.translation - truth.translation).norm() / truth.translation.norm();
    if (e_r < 1e-6 && e_t < 1e-6) return true;
  }
  return false;
}

void BM_SolveP3L(benchmark::State& state) {
  const Problems& p = GetProblems(0.0);
  std::vector<Rigid3> solutions;
  size_t i = 0;
  int64_t num_solutions = 0;
  for (auto _ : state) {
    num_solutions += SolveP3L(p.problems[i], &solutions);
    benchmark::DoNotOptimize(solutions.data());
    i = (i + 1) % p.problems.size();
  }
  int found = 0;
  for (size_t k = 0; k < p.problems.size(); ++k) {
    SolveP3L(p.problems[k], &solutions);
    found += ContainsTruth(solutions, p.truth[k]);
  }
  state.counters["solutions"] =
      benchmark::Counter(static_cast<double>(num_solutions) / state.iterations());
  state.counters["truth_found"] = benchmark::Counter(static_cast<double>(found) / p.problems.size());
}
BENCHMARK(BM_SolveP3L);

void BM_SolveP3LWithFilters(benchmark::State& state) {
  const Problems& p = GetProblems(0.0);
  std::vector<Rigid3> solutions;
  const P3LFilterOptions filters;
  size_t i = 0;
  int64_t kept = 0;
  for (auto _ : state) {
    SolveP3L(p.problems[i], &solutions);
    for (const Rigid3& s : solutions) kept += PassesP3LFilters(p.camera, s, p.matches[i], filters);
    i = (i + 1) % p.problems.size();
  }
  state.counters["kept"] = benchmark::Counter(static_cast<double>(kept) / state.iterations());
}
BENCHMARK(BM_SolveP3LWithFilters);

void BM_SolveP3LNoisy(benchmark::State& state) {
  const Problems& p = GetProblems(1.0);
  std::vector<Rigid3> solutions;
  size_t i = 0;
  for (auto _ : state) {
    SolveP3L(p.problems[i], &solutions);
    benchmark::DoNotOptimize(solutions.data());
    i = (i + 1) % p.problems.size();
  }
}
BENCHMARK(BM_SolveP3LNoisy);

void BM_MakeP3LProblem(benchmark::State& state) {
  const Problems& p = GetProblems(0.0);
  size_t i = 0;
  for (auto _ : state) {
    P3LProblem problem = MakeP3LProblem(p.camera, p.matches[i]);
    benchmark::DoNotOptimize(problem);
    i = (i + 1) % p.matches.size();
  }
}
BENCHMARK(BM_MakeP3LProblem);

void BM_RealPolynomialRootsDegree8(benchmark::State& state) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::array<double, 9>> polys(1000);
  for (auto& c : polys) {
    for (double& x : c) x = u(rng);
  }
  double roots[8];
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(RealPolynomialRoots(polys[i].data(), 8, -1, 1, roots));
    i = (i + 1) % polys.size();
  }
}
BENCHMARK(BM_RealPolynomialRootsDegree8);

}  // namespace
}  // namespace ulysse

BENCHMARK_MAIN();
