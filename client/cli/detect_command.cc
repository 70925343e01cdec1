// `ulysse detect IMAGE`: the straight segments of one image, with their count
// and detection time; --json lists them, --out draws them over the image.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "core/base/error.h"
#include "core/features/detector.h"

namespace ulysse::cli {
namespace {

struct DetectOptions {
  std::string image;
  DetectorOptions detector;
  std::string out;
  bool json = false;
};

// Each segment in its own hue, so neighbours and overlaps stay distinguishable.
cv::Mat DrawSegments(const cv::Mat& gray, const std::vector<Segment>& segments) {
  cv::Mat canvas;
  cv::cvtColor(gray, canvas, cv::COLOR_GRAY2BGR);
  for (size_t i = 0; i < segments.size(); ++i) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<double>((i * 47) % 180), 255, 255)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
    const auto& s = segments[i];
    cv::line(canvas, cv::Point2d(s.p1.x(), s.p1.y()), cv::Point2d(s.p2.x(), s.p2.y()),
             cv::Scalar(c[0], c[1], c[2]), 1, cv::LINE_AA);
  }
  return canvas;
}

nlohmann::json ToJson(const std::vector<Segment>& segments) {
  nlohmann::json array = nlohmann::json::array();
  for (const auto& s : segments) {
    array.push_back({{"p1", {s.p1.x(), s.p1.y()}},
                     {"p2", {s.p2.x(), s.p2.y()}},
                     {"length", s.length},
                     {"gradient_angle", s.gradient_angle},
                     {"gradient_magnitude", s.gradient_magnitude}});
  }
  return array;
}

int RunDetect(const DetectOptions& o) {
  std::string error;
  auto detector = MakeDetector(o.detector, &error);
  if (!detector) throw Error("--detector " + o.detector.name + ": " + error);
  const cv::Mat gray = ReadGray(o.image);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Segment> segments = detector->Detect(gray);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // With --json, stdout holds only the JSON array; the summary goes to stderr.
  std::fprintf(o.json ? stderr : stdout, "%zu segments in %.2f ms (detector %s, %dx%d)\n",
               segments.size(), ms, o.detector.name.c_str(), gray.cols, gray.rows);
  if (o.json) std::printf("%s\n", ToJson(segments).dump(2).c_str());
  if (!o.out.empty()) {
    WritePng(DrawSegments(gray, segments), o.out);
    std::fprintf(o.json ? stderr : stdout, "wrote %s\n", o.out.c_str());
  }
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto o = std::make_shared<DetectOptions>();
  CLI::App* sub = app.add_subcommand("detect", "Detect straight segments in an image");
  sub->add_option("image", o->image, "image file (read as 8-bit gray)")->required();
  std::string names;
  for (const auto& n : DetectorNames()) names += (names.empty() ? "" : ", ") + n;
  sub->add_option("--detector", o->detector.name,
                  "segment detector: " + names + " (default " + o->detector.name + ")");
  sub->add_option("--min-length", o->detector.min_length_px, "shortest segment kept, px")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--edge-operator", o->detector.edge_operator,
                  "edge points of the chain detector: canny or deriche");
  sub->add_option("--out", o->out, "overlay PNG: the segments in colour over the gray image");
  sub->add_flag("--json", o->json,
                "print the segments as a JSON array on stdout (p1, p2, length, gradient "
                "angle in radians and magnitude in gray levels per pixel); the summary goes to stderr");
  return Command{sub, [o] { return RunDetect(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
