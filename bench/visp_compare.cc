// bench_visp_compare: ViSP's model-based edge tracker (vpMbGenericTracker,
// moving edges) and ulysse's Localizer side by side on one sequence (default
// ../shared/data/teabox-blender), same frames, same first pose, no odometry,
// strides 1 2 3 4 6; one table of errors and per-frame times.
//
// Built only when CMake finds ViSP (libvisp-dev, `scripts/setup --bench`).
//
// Usage: bench_visp_compare [SEQUENCE_DIR] [--strides 1,2,3,4,6]
//                           [--max-t 0.005] [--max-r 1]
// Exit 0 when it ran, 2 when the sequence is absent or unreadable.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpConfig.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpMath.h>
#include <visp3/mbt/vpMbGenericTracker.h>
#include <visp3/mbt/vpMbtPolygon.h>
#include <visp3/me/vpMe.h>

#include "core/base/error.h"
#include "core/base/statistics.h"
#include "core/io/sequence.h"
#include "core/tracking/localizer.h"
#include "core/tracking/tracker_config.h"

#define STR2(x) #x
#define STR(x) STR2(x)

namespace ulysse {
namespace {

struct Options {
  std::filesystem::path sequence;
  std::vector<int> strides = {1, 2, 3, 4, 6};
  double max_t_m = 0.005;  // bench/run section c's teabox thresholds (--max-t 0.005 --max-r 1)
  double max_r_deg = 1.0;
};

// What one tracker gave on one processed frame.
struct FrameOutcome {
  Rigid3 world_from_cam;
  bool failed = false;  // the tracker said so: ulysse LOST, ViSP threw
  double ms = 0;        // wall time of the per-frame call only
};

struct RunSummary {
  std::string tracker;
  int stride = 1;
  int frames = 0;
  int tracked = 0;      // not failed and within max_t / max_r of ground truth
  int failed = 0;       // tracker-reported failures
  int first_lost = 0;   // 1-based frame index of the first frame not tracked (0: none)
  double t_mean = 0, t_median = 0, t_max = 0;  // camera position error, m
  double r_mean = 0;                           // rotation error, deg
  double obj_mean = 0;                         // box-in-camera translation error, m
  double ms_median = 0, ms_p95 = 0;
};

vpHomogeneousMatrix ToVisp(const Rigid3& cam_from_world) {
  const Matrix3 R = cam_from_world.RotationMatrix();
  vpHomogeneousMatrix M;  // identity
  for (unsigned i = 0; i < 3; ++i) {
    for (unsigned j = 0; j < 3; ++j) M[i][j] = R(i, j);
    M[i][3] = cam_from_world.translation(i);
  }
  return M;
}

Rigid3 FromVisp(const vpHomogeneousMatrix& M) {
  Matrix3 R;
  Vector3 t;
  for (unsigned i = 0; i < 3; ++i) {
    for (unsigned j = 0; j < 3; ++j) R(i, j) = M[i][j];
    t(i) = M[i][3];
  }
  return Rigid3(R, t);
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<size_t> Indices(size_t n, int stride) {
  std::vector<size_t> v;
  for (size_t i = 0; i < n; i += stride) v.push_back(i);
  return v;
}

// ulysse exactly as `ulysse track --sequence S --stride K --no-odometry`: default
// configuration, constant-velocity prediction, the manifest's first pose.
std::vector<FrameOutcome> RunUlysse(const Sequence& seq, const std::vector<cv::Mat>& images,
                                    const std::vector<size_t>& indices, const Rigid3& initial) {
  TrackerConfig config;
  if (config.prediction == PredictionMode::kOdometry) config.prediction = PredictionMode::kConstantVelocity;
  MotionSpec motion;
  motion.model = seq.motion;
  motion.up = seq.up;
  Localizer localizer(std::make_shared<const SiteModel>(seq.model), seq.camera, config, motion);
  if (auto why = localizer.Check()) throw Error("ulysse Localizer: " + *why);
  localizer.Reset(initial);
  std::vector<FrameOutcome> out;
  for (size_t i : indices) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepResult r = localizer.Step(images[i], Odometry::None());
    FrameOutcome f;
    f.ms = MsSince(t0);
    f.world_from_cam = r.world_from_cam;
    f.failed = r.status == TrackStatus::kLost;
    out.push_back(f);
  }
  return out;
}

// ViSP with the settings of its edge-tracker tutorial (ViSP 3.5,
// tutorial-mb-edge-tracker.cpp): vpMe mask size 5, 180 masks, range 8,
// threshold 10000 (3.5's likelihood scale), mu1 = mu2 = 0.5, sample step 4;
// faces appear at 70 deg and disappear at 80 deg; clipping near 0.1 m, far
// 100 m, plus FOV clipping; no Ogre visibility test.
std::vector<FrameOutcome> RunVisp(const Sequence& seq, const std::vector<vpImage<unsigned char>>& images,
                                  const std::vector<size_t>& indices, const Rigid3& initial) {
  vpMbGenericTracker tracker(1, vpMbGenericTracker::EDGE_TRACKER);
  vpMe me;
  me.setMaskSize(5);
  me.setMaskNumber(180);
  me.setRange(8);
  me.setThreshold(10000);
  me.setMu1(0.5);
  me.setMu2(0.5);
  me.setSampleStep(4);
  tracker.setMovingEdge(me);
  vpCameraParameters cam;
  // Pinhole part only: ViSP's distortion model is not OpenCV's (main() warns).
  cam.initPersProjWithoutDistortion(seq.camera.fx, seq.camera.fy, seq.camera.cx, seq.camera.cy);
  tracker.setCameraParameters(cam);
  tracker.setAngleAppear(vpMath::rad(70));
  tracker.setAngleDisappear(vpMath::rad(80));
  tracker.setNearClippingDistance(0.1);
  tracker.setFarClippingDistance(100.0);
  tracker.setClipping(tracker.getClipping() | vpMbtPolygon::FOV_CLIPPING);
  tracker.setOgreVisibilityTest(false);
  {
    // loadModel prints the model's counts on std::cout; keep the table clean.
    std::ostringstream sink;
    std::streambuf* const saved = std::cout.rdbuf(sink.rdbuf());
    try {
      tracker.loadModel(seq.model_path.string());
    } catch (...) {
      std::cout.rdbuf(saved);
      throw;
    }
    std::cout.rdbuf(saved);
  }
  tracker.initFromPose(images[indices.front()], ToVisp(initial.Inverse()));

  std::vector<FrameOutcome> out;
  Rigid3 last = initial;
  for (size_t i : indices) {
    FrameOutcome f;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      tracker.track(images[i]);
      f.ms = MsSince(t0);
      vpHomogeneousMatrix cMo;
      tracker.getPose(cMo);
      last = FromVisp(cMo).Inverse();
    } catch (const vpException&) {
      f.ms = MsSince(t0);
      f.failed = true;  // keeps the last pose, goes on like a live loop would
    } catch (const std::exception&) {
      f.ms = MsSince(t0);
      f.failed = true;
    }
    f.world_from_cam = last;
    out.push_back(f);
  }
  return out;
}

RunSummary Score(const std::string& name, int stride, const Sequence& seq, const std::vector<size_t>& indices,
                 const std::vector<FrameOutcome>& frames, const Options& o) {
  RunSummary s;
  s.tracker = name;
  s.stride = stride;
  s.frames = static_cast<int>(frames.size());
  std::vector<double> t_err, r_err, obj_err, ms;
  for (size_t k = 0; k < frames.size(); ++k) {
    const FrameOutcome& f = frames[k];
    ms.push_back(f.ms);
    s.failed += f.failed;
    const StampedPose* gt = FindNearestPose(seq.groundtruth, seq.frames[indices[k]].timestamp);
    bool ok = false;
    if (gt && f.world_from_cam.IsFinite()) {
      // The metrics of `ulysse track` / `ulysse eval`.
      const double te = PositionDistance(f.world_from_cam, gt->pose);
      const double re = RotationDistanceDeg(f.world_from_cam, gt->pose);
      const double oe = (f.world_from_cam.Inverse().translation - gt->pose.Inverse().translation).norm();
      t_err.push_back(te);
      r_err.push_back(re);
      obj_err.push_back(oe);
      ok = !f.failed && te <= o.max_t_m && re <= o.max_r_deg;
    }
    s.tracked += ok;
    if (!ok && s.first_lost == 0) s.first_lost = static_cast<int>(indices[k]) + 1;
  }
  s.t_mean = Mean(t_err);
  s.t_median = Percentile(t_err, 0.5);
  s.t_max = t_err.empty() ? 0 : *std::max_element(t_err.begin(), t_err.end());
  s.r_mean = Mean(r_err);
  s.obj_mean = Mean(obj_err);
  s.ms_median = Percentile(ms, 0.5);
  s.ms_p95 = Percentile(ms, 0.95);
  return s;
}

bool ParseStrides(const std::string& text, std::vector<int>* strides) {
  strides->clear();
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 1) return false;
    strides->push_back(static_cast<int>(v));
  }
  return !strides->empty();
}

int Run(int argc, char** argv) {
  Options o;
  const char* env = std::getenv("ULYSSE_TEABOX");
  o.sequence = env ? std::filesystem::path(env)
                   : std::filesystem::path(ULYSSE_SHARED_DATA_DIR) / "teabox-blender";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "-h" || a == "--help") {
      std::printf("usage: %s [SEQUENCE_DIR] [--strides 1,2,3,4,6] [--max-t 0.005] [--max-r 1]\n"
                  "default SEQUENCE_DIR: $ULYSSE_TEABOX or ../shared/data/teabox-blender\n", argv[0]);
      return 0;
    } else if (a == "--strides" && has_value) {
      if (!ParseStrides(argv[++i], &o.strides)) {
        std::fprintf(stderr, "bench_visp_compare: --strides wants positive integers, e.g. 1,2,3\n");
        return 2;
      }
    } else if (a == "--max-t" && has_value) {
      o.max_t_m = std::atof(argv[++i]);
    } else if (a == "--max-r" && has_value) {
      o.max_r_deg = std::atof(argv[++i]);
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "bench_visp_compare: unknown option %s (see --help)\n", a.c_str());
      return 2;
    } else {
      o.sequence = a;
    }
  }

  // Single thread for both: OpenCV (ulysse's detector) and OpenMP (ViSP).
  cv::setNumThreads(1);
  omp_set_num_threads(1);

  if (!std::filesystem::is_directory(o.sequence)) {
    std::fprintf(stderr, "bench_visp_compare: no sequence folder at %s (pass SEQUENCE_DIR or set ULYSSE_TEABOX)\n",
                 o.sequence.string().c_str());
    return 2;
  }
  Sequence seq;
  try {
    seq = LoadSequence(o.sequence);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_visp_compare: cannot read the sequence: %s\n", e.what());
    return 2;
  }
  if (seq.frames.empty() || seq.groundtruth.empty() || !seq.initial_world_from_cam) {
    std::fprintf(stderr, "bench_visp_compare: %s needs frames, ground truth and an initial_pose\n",
                 o.sequence.string().c_str());
    return 2;
  }
  if (seq.model_path.extension() != ".cao") {
    std::fprintf(stderr, "bench_visp_compare: ViSP needs a .cao model, the sequence has %s\n",
                 seq.model_path.string().c_str());
    return 2;
  }
  // The first pose of `ulysse track` (--init auto/pose): the manifest's initial_pose.
  const Rigid3 initial = *seq.initial_world_from_cam;

  // Decoded once, outside the timers; each tracker gets its own image type.
  std::vector<cv::Mat> images(seq.frames.size());
  std::vector<vpImage<unsigned char>> visp_images(seq.frames.size());
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    images[i] = cv::imread(seq.frames[i].path.string(), cv::IMREAD_GRAYSCALE);
    if (images[i].empty()) {
      std::fprintf(stderr, "bench_visp_compare: cannot read the image %s\n", seq.frames[i].path.string().c_str());
      return 2;
    }
    vpImageConvert::convert(images[i], visp_images[i]);
  }

  std::printf("bench_visp_compare: %s, %zu frames %dx%d, model %s; ViSP %s vpMbGenericTracker EDGE_TRACKER "
              "(tutorial settings) vs ulysse Localizer (default configuration); no odometry, "
              "first pose = initial_pose; 1 thread (cv::setNumThreads(1), omp_set_num_threads(1))\n",
              std::filesystem::weakly_canonical(o.sequence).string().c_str(), seq.frames.size(), images[0].cols, images[0].rows,
              seq.model_path.filename().string().c_str(), STR(VISP_VERSION));
  if (seq.camera.HasDistortion()) {
    std::printf("warning: the camera has lens distortion; ViSP gets only its pinhole part\n");
  }

  std::vector<RunSummary> rows;
  for (int stride : o.strides) {
    const std::vector<size_t> indices = Indices(seq.frames.size(), stride);
    rows.push_back(Score("visp", stride, seq, indices, RunVisp(seq, visp_images, indices, initial), o));
    rows.push_back(Score("ulysse", stride, seq, indices, RunUlysse(seq, images, indices, initial), o));
  }

  std::printf("%-7s %6s %6s %7s %6s %5s | %22s | %7s | %8s | %6s %6s\n", "tracker", "stride", "frames",
              "tracked", "failed", "lost@", "camera position mm", "rot deg", "box-cam", "ms p50", "ms p95");
  std::printf("%-7s %6s %6s %7s %6s %5s | %6s %6s %8s | %7s | %8s | %6s %6s\n", "", "", "", "", "", "",
              "mean", "median", "max", "mean", "mean mm", "", "");
  for (const RunSummary& s : rows) {
    std::printf("%-7s %6d %6d %7d %6d %5s | %6.2f %6.2f %8.2f | %7.3f | %8.2f | %6.2f %6.2f\n",
                s.tracker.c_str(), s.stride, s.frames, s.tracked, s.failed,
                s.first_lost ? std::to_string(s.first_lost).c_str() : "-", s.t_mean * 1e3, s.t_median * 1e3,
                s.t_max * 1e3, s.r_mean, s.obj_mean * 1e3, s.ms_median, s.ms_p95);
  }
  std::printf("tracked: not failed and within %.3g mm / %.3g deg of ground truth; failed: ulysse LOST or ViSP "
              "track() threw; lost@: first frame (1-based) not tracked.\n"
              "camera position: |camera centre - true centre| (ulysse track's t error); rot: angle of the "
              "relative rotation; box-cam: |t(cMo) - t(cMo true)|, the box's translation in the camera frame "
              "(ViSP's usual figure). Errors over every processed frame, init frame included.\n"
              "ms: wall time of the per-frame call only (ViSP track(), ulysse Localizer::Step incl. detection), "
              "images decoded beforehand.\n",
              o.max_t_m * 1e3, o.max_r_deg);
  return 0;
}

}  // namespace
}  // namespace ulysse

int main(int argc, char** argv) {
  try {
    return ulysse::Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_visp_compare: %s\n", e.what());
    return 1;
  }
}
