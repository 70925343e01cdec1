#pragma once
// Summary figures of a sample (errors, latencies) as the CLI and the
// benchmarks print them, one definition for all.
#include <algorithm>
#include <cmath>
#include <vector>

namespace ulysse {

// The q-quantile (0 <= q <= 1), interpolated linearly between the two
// nearest ranks (numpy's default: the median of an even count is the middle
// pair's mean). 0 for an empty sample.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(v.size() - 1, i + 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

inline double Median(std::vector<double> v) { return Percentile(std::move(v), 0.5); }

// 0 for an empty sample.
inline double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0 : sum / static_cast<double>(v.size());
}

// 0 for an empty sample.
inline double Max(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

}  // namespace ulysse
