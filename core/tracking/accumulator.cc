#include "core/tracking/accumulator.h"

#include <cmath>
#include <cstdlib>
#include <utility>

namespace ulysse {

PoseAccumulator::PoseAccumulator(std::vector<int> dims, std::array<double, 6> bins)
    : dims_(std::move(dims)), bins_(bins) {}

bool PoseAccumulator::Add(const std::array<double, 6>& params, int tag) {
  Key key{};
  for (int d : dims_) {
    if (!std::isfinite(params[d])) return false;
    key[d] = static_cast<long long>(std::floor(params[d] / bins_[d]));
  }
  cells_[key].push_back(static_cast<int>(entries_.size()));
  entries_.push_back({params, tag});
  return true;
}

PoseAccumulator::Peak PoseAccumulator::FindPeak() const {
  Peak peak;
  if (cells_.empty()) return peak;
  auto chebyshev = [this](const Key& a, const Key& b) {
    long long m = 0;
    for (int d : dims_) m = std::max(m, std::llabs(a[d] - b[d]));
    return m;
  };
  // Neighbourhood sums over occupied cells only: the grid is sparse (a few
  // hundred votes), so the pairwise loop is cheaper than visiting 3^n cells.
  std::vector<std::pair<const Key*, int>> sums;
  sums.reserve(cells_.size());
  for (const auto& [key, members] : cells_) {
    int sum = 0;
    for (const auto& [other, other_members] : cells_) {
      if (chebyshev(key, other) <= 1) sum += static_cast<int>(other_members.size());
    }
    sums.push_back({&key, sum});
  }
  size_t best = 0;
  for (size_t i = 1; i < sums.size(); ++i) {
    const int a = sums[i].second, b = sums[best].second;
    const int ca = static_cast<int>(cells_.at(*sums[i].first).size());
    const int cb = static_cast<int>(cells_.at(*sums[best].first).size());
    if (a > b || (a == b && ca > cb)) best = i;
  }
  const Key& peak_key = *sums[best].first;
  peak.valid = true;
  peak.votes = sums[best].second;
  peak.cell_votes = static_cast<int>(cells_.at(peak_key).size());
  const Key* runner_key = nullptr;
  for (const auto& [key, sum] : sums) {
    if (chebyshev(*key, peak_key) > 2 && sum > peak.runner_up) {
      peak.runner_up = sum;
      runner_key = key;
    }
  }
  auto mean_around = [&](const Key& centre, std::array<double, 6>* mean, std::vector<int>* tags) {
    int n = 0;
    for (const auto& [key, members] : cells_) {
      if (chebyshev(key, centre) > 1) continue;
      for (int e : members) {
        for (int d : dims_) (*mean)[d] += entries_[e].params[d];
        if (tags) tags->push_back(entries_[e].tag);
        ++n;
      }
    }
    for (int d : dims_) (*mean)[d] /= n;
  };
  mean_around(peak_key, &peak.mean, &peak.tags);
  if (runner_key) mean_around(*runner_key, &peak.runner_up_mean, nullptr);
  return peak;
}

bool PoseAccumulator::HasClearPeak(int min_votes, double ratio) const {
  const Peak p = FindPeak();
  return p.valid && p.votes >= min_votes && p.votes >= ratio * p.runner_up;
}

}  // namespace ulysse
