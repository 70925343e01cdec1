#pragma once
// The flags of the benchmarks that run on a sequence's frames, read before
// Google Benchmark's (which rejects unknown ones):
//   --frames=N      length of the simulated airlock run made when no sequence is given
//   --sequence=DIR  use this recorded or simulated run instead
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

namespace ulysse {

struct FrameBenchFlags {
  int frames = 0;        // the default is the caller's
  std::string sequence;  // empty: simulate
};

// Takes our flags out of argv, pins OpenCV to one thread and initializes
// Google Benchmark; false (after its message) when a flag is unknown.
inline bool InitFrameBench(int argc, char** argv, int min_frames, FrameBenchFlags* flags) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--frames=", 9) == 0) {
      flags->frames = std::max(min_frames, std::atoi(argv[i] + 9));
    } else if (std::strncmp(argv[i], "--sequence=", 11) == 0) {
      flags->sequence = argv[i] + 11;
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  cv::setNumThreads(1);
  benchmark::Initialize(&n, args.data());
  return !benchmark::ReportUnrecognizedArguments(n, args.data());
}

}  // namespace ulysse
