// Google Benchmark of the tracker's stages on 640x480 frames, one thread
// (cv::setNumThreads(1)). At start-up a short simulated airlock run (odometry
// at 75 %, seed 3, the site's noise, blur and clutter) is written to a temp
// directory and tracked once; the state before each frame is kept so that
// every benchmark iteration replays one real step from its real past.
//
//   BM_Detect       detection + gradients (+ undistortion when the lens has some),
//                   in buffers reused from one frame to the next as Step does
//   BM_M3Candidates visible edges at the prediction + M3's candidate search
//   BM_M4Match      visible edges + one M4 matching at the step's final pose
//   BM_Step/<strategy>  Localizer::Step, strategy "prediction-first" (default)
//                   or "m3" (the paper's M3 at every step); counters give the
//                   median and 95th percentile of the step's own stage times.
//   BM_Step/prediction-first/full-image  the same with bands.enabled false:
//                   segments searched in the whole image on every frame
//                   instead of bands around the predicted edges (issue 12
//                   §2); "coverage" is the mean share of the image searched
//   BM_Step/prediction-first/no-integrity  the same with integrity.enabled
//                   false: the difference is what the checks cost (issue 10:
//                   <= 0.5 ms); Google Benchmark interleaves nothing, so
//                   compare the two from one run (--benchmark_repetitions).
//
// BM_StepTwoThreads runs two localizers at once, one per thread, and
// reports frames/s over both (items_per_second, wall clock): what the tracker
// alone reaches on two cores, the reference of the service benchmark.
//
// Usage: bench_tracker [--frames=N] [--sequence=DIR] [google benchmark flags]
//   --sequence=DIR  replay this recorded or simulated run instead (it needs an
//                   initial pose); bench/replay passes the frames it streams
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench/frame_bench_flags.h"
#include "core/base/error.h"
#include "core/base/statistics.h"
#include "core/features/detection_scratch.h"
#include "core/features/detector.h"
#include "core/features/frame_segments.h"
#include "core/io/sequence.h"
#include "core/scene/visibility.h"
#include "core/tracking/localizer.h"
#include "core/tracking/m3_matching.h"
#include "core/tracking/m4_matching.h"
#include "sim/run_generator.h"
#include "sim/site.h"

namespace ulysse {
namespace {

int g_frames = 20;  // frames of the simulated run (--frames=N)
std::string g_sequence;  // --sequence=DIR: replay this run instead of simulating one

// One frame of the replay: the image, its odometry, the state before the step
// and what the step found.
struct Frame {
  cv::Mat gray;
  Odometry odometry;
  LocalizerState before;
  StepResult result;
};

struct Fixture {
  std::filesystem::path dir;
  Sequence seq;
  std::shared_ptr<const SiteModel> model;
  MotionSpec motion;
  std::vector<Frame> frames;
  int lost = 0;

  ~Fixture() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

Fixture* g_fixture = nullptr;

void BuildFixture() {
  auto f = std::make_unique<Fixture>();
  std::string source;
  if (g_sequence.empty()) {
    f->dir = std::filesystem::temp_directory_path() / ("ulysse_bench_tracker_" + std::to_string(::getpid()));
    std::filesystem::remove_all(f->dir);
    const sim::Site site = sim::LoadSite(std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / "airlock");
    sim::RunOptions run;
    run.frames = g_frames;
    run.odometry_scale = 0.75;
    run.seed = 3;
    source = "simulated airlock (" + sim::GenerateRun(site, run, f->dir).Brief() + ")";
    f->seq = LoadSequence(f->dir);
  } else {
    f->seq = LoadSequence(g_sequence);
    source = g_sequence;
  }
  if (!f->seq.initial_world_from_cam) throw Error(f->seq.directory.string() + ": the run has no initial pose");
  f->model = std::make_shared<const SiteModel>(f->seq.model);
  f->motion.model = f->seq.motion;
  f->motion.up = f->seq.up;

  Localizer localizer(f->model, f->seq.camera, TrackerConfig{}, f->motion);
  if (auto why = localizer.Check()) throw Error(*why);
  localizer.Reset(*f->seq.initial_world_from_cam);
  for (const FrameRef& ref : f->seq.frames) {
    Frame fr;
    fr.gray = cv::imread(ref.path.string(), cv::IMREAD_GRAYSCALE);
    if (fr.gray.empty()) throw Error(ref.path.string() + ": cannot read the frame");
    for (const StampedPose& o : f->seq.odometry) {
      if (std::abs(o.timestamp - ref.timestamp) < 1e-6) fr.odometry = Odometry::Absolute(o.pose);
    }
    fr.before = localizer.state();
    fr.result = localizer.Step(fr.gray, fr.odometry);
    f->lost += fr.result.status == TrackStatus::kLost;
    f->frames.push_back(std::move(fr));
  }
  std::printf("bench_tracker: %s, %zu frames %dx%d, %d LOST in the reference pass\n", source.c_str(),
              f->frames.size(), f->seq.camera.width, f->seq.camera.height, f->lost);
  g_fixture = f.release();
}

// The localizer's detection: segments, gradients, undistorted endpoints, in
// buffers kept from one frame to the next as the Localizer keeps its own.
std::vector<Segment> DetectLikeStep(const SegmentDetector& detector, const Camera& camera, const cv::Mat& gray,
                                    DetectionScratch* scratch) {
  std::vector<Segment> segments;
  DetectFrameSegments(detector, camera, gray, scratch, &segments);
  return segments;
}

void BM_Detect(benchmark::State& state) {
  const Fixture& f = *g_fixture;
  std::string error;
  const auto detector = MakeDetector(TrackerConfig{}.detector, &error);
  if (!detector) {
    state.SkipWithError(error.c_str());
    return;
  }
  DetectionScratch scratch;
  std::vector<Segment> s;
  size_t k = 0;
  double segments = 0;
  for (auto _ : state) {
    DetectFrameSegments(*detector, f.seq.camera, f.frames[k % f.frames.size()].gray, &scratch, &s);
    segments += static_cast<double>(s.size());
    benchmark::DoNotOptimize(s.data());
    ++k;
  }
  state.counters["segments"] = benchmark::Counter(segments / std::max<size_t>(k, 1));
}

void BM_M3Candidates(benchmark::State& state) {
  const Fixture& f = *g_fixture;
  std::string error;
  const auto detector = MakeDetector(TrackerConfig{}.detector, &error);
  const TrackerConfig config;
  // Precomputed per frame: segments and the previous step's matches. The
  // prediction is the previous pose (the benchmark measures the search, not
  // the odometry).
  std::vector<std::vector<Segment>> segments;
  std::vector<std::vector<PreviousMatch>> previous;
  std::vector<Rigid3> cam_from_world;
  DetectionScratch scratch;
  for (size_t i = 1; i < f.frames.size(); ++i) {
    segments.push_back(DetectLikeStep(*detector, f.seq.camera, f.frames[i].gray, &scratch));
    std::vector<PreviousMatch> p;
    for (const MatchedEdge& m : f.frames[i].before.matched) p.push_back({m.edge_id, m.segment});
    previous.push_back(std::move(p));
    cam_from_world.push_back(f.frames[i].before.world_from_cam.Inverse());
  }
  size_t k = 0;
  double candidates = 0;
  for (auto _ : state) {
    const size_t i = k % segments.size();
    const auto visible = VisibleEdges(*f.model, f.seq.camera, cam_from_world[i]);
    const auto cands = FindM3Candidates(visible, segments[i], previous[i], config.m3.match);
    for (const auto& c : cands) candidates += static_cast<double>(c.size());
    benchmark::DoNotOptimize(cands.data());
    ++k;
  }
  state.counters["candidates"] = benchmark::Counter(candidates / std::max<size_t>(k, 1));
}

// MatchM4 at each frame's final pose; with state.range(0) != 0 also the band
// sides (FindBandPartners once per frame, as RefineM4 does, and the refusal).
void BM_M4Match(benchmark::State& state) {
  const Fixture& f = *g_fixture;
  const bool bands = state.range(0) != 0;
  std::string error;
  const auto detector = MakeDetector(TrackerConfig{}.detector, &error);
  const TrackerConfig config;
  M4MatchOptions o;
  o.face_border.refuse_bands = bands;
  o.max_distance_px = config.m4.max_distance_px;
  o.max_angle_deg = config.m4.max_angle_deg;
  o.min_length_px = config.m4.min_length_px;
  o.min_overlap_fraction = config.m4.min_overlap_fraction;
  std::vector<std::vector<Segment>> segments;
  std::vector<std::map<int, Segment>> previous;
  std::vector<Rigid3> cam_from_world;
  DetectionScratch scratch;
  for (size_t i = 1; i < f.frames.size(); ++i) {
    segments.push_back(DetectLikeStep(*detector, f.seq.camera, f.frames[i].gray, &scratch));
    std::map<int, Segment> p;
    for (const MatchedEdge& m : f.frames[i].before.matched) p[m.edge_id] = m.segment;
    previous.push_back(std::move(p));
    cam_from_world.push_back(f.frames[i].result.world_from_cam.Inverse());
  }
  size_t k = 0;
  double matched = 0;
  for (auto _ : state) {
    const size_t i = k % segments.size();
    const auto visible = VisibleEdges(*f.model, f.seq.camera, cam_from_world[i]);
    const auto m = MatchM4(visible, segments[i], previous[i], o, FindBandPartners(segments[i], o.face_border));
    matched += static_cast<double>(m.size());
    benchmark::DoNotOptimize(m.data());
    ++k;
  }
  state.counters["matched"] = benchmark::Counter(matched / std::max<size_t>(k, 1));
}

// One Step per iteration, cycling over frames 2..N, each from the state the
// reference pass had before it.
void BM_Step(benchmark::State& state, const std::string& strategy, bool integrity = true, bool bands = true) {
  const Fixture& f = *g_fixture;
  TrackerConfig config;
  config.strategy = strategy;
  config.integrity.enabled = integrity;
  config.bands.enabled = bands;
  Localizer localizer(f.model, f.seq.camera, config, f.motion);
  std::vector<double> detect, m3, m4, total;
  double matched = 0, error_px = 0, coverage = 0;
  int lost = 0;
  size_t k = 0;
  const size_t n = f.frames.size() - 1;
  for (auto _ : state) {
    state.PauseTiming();
    const Frame& fr = f.frames[1 + k % n];
    localizer.Restore(fr.before);
    state.ResumeTiming();
    const StepResult r = localizer.Step(fr.gray, fr.odometry);
    benchmark::DoNotOptimize(r.world_from_cam.translation.data());
    detect.push_back(r.times.detect_ms);
    m3.push_back(r.times.m3_ms);
    m4.push_back(r.times.m4_ms);
    total.push_back(r.times.total_ms);
    matched += static_cast<double>(r.matched.size());
    error_px += r.mean_error_px;
    coverage += r.detection_coverage;
    lost += r.status == TrackStatus::kLost;
    ++k;
  }
  state.SetItemsProcessed(static_cast<int64_t>(k));
  const double count = static_cast<double>(std::max<size_t>(k, 1));
  // Averaged over threads (BM_StepTwoThreads): each thread gives its own.
  const auto avg = [](double v) { return benchmark::Counter(v, benchmark::Counter::kAvgThreads); };
  state.counters["matched"] = avg(matched / count);
  state.counters["err_px"] = avg(error_px / count);
  state.counters["coverage"] = avg(coverage / count);
  state.counters["lost"] = lost;
  state.counters["detect_p50"] = avg(Percentile(detect, 0.5));
  state.counters["detect_p95"] = avg(Percentile(detect, 0.95));
  state.counters["m3_p50"] = avg(Percentile(m3, 0.5));
  state.counters["m3_p95"] = avg(Percentile(m3, 0.95));
  state.counters["m4_p50"] = avg(Percentile(m4, 0.5));
  state.counters["m4_p95"] = avg(Percentile(m4, 0.95));
  state.counters["total_p50"] = avg(Percentile(total, 0.5));
  state.counters["total_p95"] = avg(Percentile(total, 0.95));
}

}  // namespace
}  // namespace ulysse

int main(int argc, char** argv) {
  ulysse::FrameBenchFlags flags;
  flags.frames = ulysse::g_frames;
  if (!ulysse::InitFrameBench(argc, argv, 3, &flags)) return 1;
  ulysse::g_frames = flags.frames;
  ulysse::g_sequence = flags.sequence;
  try {
    ulysse::BuildFixture();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_tracker: %s\n", e.what());
    return 1;
  }
  benchmark::RegisterBenchmark("BM_Detect", ulysse::BM_Detect)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_M3Candidates", ulysse::BM_M3Candidates)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_M4Match", ulysse::BM_M4Match)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
  for (const char* strategy : {"prediction-first", "m3"}) {
    benchmark::RegisterBenchmark((std::string("BM_Step/") + strategy).c_str(),
                                 [strategy](benchmark::State& s) { ulysse::BM_Step(s, strategy); })
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("BM_Step/prediction-first/full-image",
                               [](benchmark::State& s) { ulysse::BM_Step(s, "prediction-first", true, false); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_Step/prediction-first/no-integrity",
                               [](benchmark::State& s) { ulysse::BM_Step(s, "prediction-first", false); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_StepTwoThreads/prediction-first",
                               [](benchmark::State& s) { ulysse::BM_Step(s, "prediction-first"); })
      ->Unit(benchmark::kMillisecond)
      ->Threads(2)
      ->UseRealTime();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  delete ulysse::g_fixture;
  return 0;
}
