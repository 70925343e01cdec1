// Segment detectors on the teabox sequence: time per frame on one core, segments
// per frame, and recall of the visible model edges projected with the ground
// truth. Usage: bench_detectors [SEQUENCE_DIR] (default: shared teabox-blender).
//
// A visible edge piece counts as recovered when the segments that lie on it
// (angle < 3 deg, both ends of the projected piece within 2 px of the segment's
// line) cover at least half of its length by their orthogonal projections.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/base/error.h"
#include "core/features/detector.h"
#include "core/features/segment_coverage.h"
#include "core/io/sequence.h"
#include "core/scene/visibility.h"

namespace ulysse {
namespace {

constexpr double kMinCover = 0.5;  // CoveredFraction's defaults: 2 px, 3 degrees

struct Config {
  std::string label;
  DetectorOptions options;
};

int Run(int argc, char** argv) {
  const std::filesystem::path dir =
      argc > 1 ? std::filesystem::path(argv[1])
               : std::filesystem::path(ULYSSE_SHARED_DATA_DIR) / "teabox-blender";
  cv::setNumThreads(1);
  const Sequence seq = LoadSequence(dir);
  if (seq.groundtruth.empty()) throw Error(dir.string() + ": the sequence has no ground truth");

  struct Frame {
    cv::Mat gray;
    std::vector<VisibleEdge> edges;
  };
  std::vector<Frame> frames;
  VisibilityOptions visibility;
  visibility.min_length_px = 10;
  for (const auto& ref : seq.frames) {
    const StampedPose* gt = FindNearestPose(seq.groundtruth, ref.timestamp);
    if (!gt) continue;
    Frame f;
    f.gray = cv::imread(ref.path.string(), cv::IMREAD_GRAYSCALE);
    if (f.gray.empty()) throw Error(ref.path.string() + ": cannot read the image");
    f.edges = VisibleEdges(seq.model, seq.camera, gt->pose.Inverse(), visibility);
    frames.push_back(std::move(f));
  }
  size_t total_edges = 0;
  for (const auto& f : frames) total_edges += f.edges.size();
  std::printf("%s: %zu frames %dx%d, %zu visible model edge pieces (%.2f per frame), 1 thread\n",
              dir.string().c_str(), frames.size(), seq.camera.width, seq.camera.height, total_edges,
              frames.empty() ? 0.0 : double(total_edges) / frames.size());

  std::vector<Config> configs;
  for (const auto& name : DetectorNames()) {
    Config c;
    c.label = name;
    c.options.name = name;
    configs.push_back(c);
    if (name == "chain") {
      c.label = "chain/deriche";
      c.options.edge_operator = "deriche";
      configs.push_back(c);
    }
  }
  std::printf("\n| detector | ms/frame (median) | segments/frame | recall of visible edges |\n");
  std::printf("|---|---|---|---|\n");
  for (const auto& config : configs) {
    std::string error;
    auto detector = MakeDetector(config.options, &error);
    if (!detector) {
      std::printf("| %s | unavailable: %s | | |\n", config.label.c_str(), error.c_str());
      continue;
    }
    std::vector<double> ms;
    size_t segments_total = 0, recovered = 0;
    for (const auto& f : frames) {
      // Best of 3 runs per frame: the machine is shared, the minimum is the
      // detector's own cost; the median over frames is what the table reports.
      double best = 1e30;
      std::vector<Segment> segments;
      for (int r = 0; r < 3; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        segments = detector->Detect(f.gray);
        const auto t1 = std::chrono::steady_clock::now();
        best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
      }
      ms.push_back(best);
      if (seq.camera.HasDistortion())  // model edges are in ideal pixels
        for (auto& s : segments) s.p1 = seq.camera.Undistort(s.p1), s.p2 = seq.camera.Undistort(s.p2), UpdateGeometry(&s);
      segments_total += segments.size();
      for (const auto& e : f.edges) recovered += CoveredFraction(e.p1, e.p2, segments) >= kMinCover;
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms.empty() ? 0 : ms[ms.size() / 2];
    std::printf("| %s | %.2f | %.1f | %.3f (%zu/%zu) |\n", config.label.c_str(), median,
                frames.empty() ? 0.0 : double(segments_total) / frames.size(),
                total_edges ? double(recovered) / total_edges : 0.0, recovered, total_edges);
  }
  return 0;
}

}  // namespace
}  // namespace ulysse

int main(int argc, char** argv) {
  try {
    return ulysse::Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_detectors: %s\n", e.what());
    return 2;
  }
}
