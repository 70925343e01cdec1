#pragma once
// M3's vote: each filtered M1 solution votes, with its motion parameters
// relative to the prediction, into a cell of a sparse grid over the chosen
// parameters (planar: dRy, dTx, dTz; free: all six). The peak is the cell
// whose 3^n neighbourhood (itself and the cells at most one step away in
// every parameter) holds the most votes; the pose at the peak is the mean of
// the solutions in that neighbourhood.
#include <array>
#include <map>
#include <vector>

namespace ulysse {

class PoseAccumulator {
 public:
  // `dims`: which of the six parameters (rx, ry, rz, tx, ty, tz) are voted on;
  // `bins`: cell size of each of the six (only those of `dims` are used).
  PoseAccumulator(std::vector<int> dims, std::array<double, 6> bins);

  // Non-finite parameters are ignored (returns false).
  bool Add(const std::array<double, 6>& params, int tag);
  int votes() const { return static_cast<int>(entries_.size()); }

  struct Peak {
    bool valid = false;      // at least one vote
    int votes = 0;           // in the neighbourhood of the peak cell
    int cell_votes = 0;      // in the peak cell itself
    int runner_up = 0;       // best neighbourhood not overlapping the peak's
    std::array<double, 6> runner_up_mean{};  // its solutions' mean (when runner_up > 0)
    std::array<double, 6> mean{};  // of the neighbourhood's solutions (voted dims; others 0)
    std::vector<int> tags;   // of the neighbourhood's solutions
  };
  Peak FindPeak() const;
  // A clear peak: at least min_votes, and at least ratio times the runner-up.
  bool HasClearPeak(int min_votes, double ratio) const;

 private:
  using Key = std::array<long long, 6>;
  struct Entry {
    std::array<double, 6> params;
    int tag;
  };
  std::vector<int> dims_;
  std::array<double, 6> bins_;
  std::vector<Entry> entries_;
  std::map<Key, std::vector<int>> cells_;  // entry indices per cell
};

}  // namespace ulysse
