// Segment detectors on synthetic images whose edges are known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/features/detector.h"
#include "core/features/segment_coverage.h"

namespace ulysse {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A filled polygon rendered 8x supersampled then area-averaged, so each border
// pixel holds its true coverage: the edges lie where `corners` say (pixel
// centres at integer coordinates), to ~1/8 px.
cv::Mat RenderPolygon(cv::Size size, const std::vector<Vector2>& corners, int inside, int outside,
                      double noise_sigma, int seed) {
  constexpr int kSuper = 8, kShift = 8;
  cv::Mat big(size.height * kSuper, size.width * kSuper, CV_8UC1, cv::Scalar(outside));
  std::vector<cv::Point> poly;
  for (const auto& c : corners) {
    const double bx = (c.x() + 0.5) * kSuper - 0.5, by = (c.y() + 0.5) * kSuper - 0.5;
    poly.emplace_back(static_cast<int>(std::lround(bx * (1 << kShift))),
                      static_cast<int>(std::lround(by * (1 << kShift))));
  }
  cv::fillPoly(big, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(inside), cv::LINE_8, kShift);
  cv::Mat small;
  cv::resize(big, small, size, 0, 0, cv::INTER_AREA);
  if (noise_sigma > 0) {
    cv::Mat noise(size, CV_32F), f;
    cv::theRNG().state = static_cast<uint64_t>(seed);
    cv::randn(noise, 0, noise_sigma);
    small.convertTo(f, CV_32F);
    f += noise;
    f.convertTo(small, CV_8U);  // saturates
  }
  return small;
}

std::vector<Vector2> RotatedRectangle(Vector2 centre, double w, double h, double angle_deg) {
  const double a = Deg2Rad(angle_deg);
  const Vector2 u(std::cos(a), std::sin(a)), v(-std::sin(a), std::cos(a));
  return {centre - 0.5 * w * u - 0.5 * h * v, centre + 0.5 * w * u - 0.5 * h * v,
          centre + 0.5 * w * u + 0.5 * h * v, centre - 0.5 * w * u + 0.5 * h * v};
}

double LineDistance(const Vector2& a, const Vector2& b, const Vector2& q) {
  const Vector2 d = (b - a).normalized();
  return std::abs(d.x() * (q.y() - a.y()) - d.y() * (q.x() - a.x()));
}

double AngleBetweenLinesDeg(const Vector2& d1, const Vector2& d2) {
  const double c = std::abs(d1.normalized().dot(d2.normalized()));
  return Rad2Deg(std::acos(std::min(1.0, c)));
}

// The segment lying on side a-b: both endpoints within tol_px of its line,
// direction within tol_deg, and covering at least half of it. nullptr if none.
const Segment* FindSide(const std::vector<Segment>& segments, const Vector2& a, const Vector2& b,
                        double tol_px, double tol_deg) {
  const Segment* best = nullptr;
  double best_cover = 0.5;
  const Vector2 d = (b - a).normalized();
  const double len = (b - a).norm();
  for (const auto& s : segments) {
    if (AngleBetweenLinesDeg(s.direction, d) > tol_deg) continue;
    if (LineDistance(a, b, s.p1) > tol_px || LineDistance(a, b, s.p2) > tol_px) continue;
    double t1 = d.dot(s.p1 - a) / len, t2 = d.dot(s.p2 - a) / len;
    if (t1 > t2) std::swap(t1, t2);
    const double cover = std::max(0.0, std::min(1.0, t2) - std::max(0.0, t1));
    if (cover > best_cover) best_cover = cover, best = &s;
  }
  return best;
}

std::unique_ptr<SegmentDetector> Make(const std::string& name, const std::string& op = "canny") {
  DetectorOptions options;
  options.name = name;
  options.edge_operator = op;
  std::string error;
  auto detector = MakeDetector(options, &error);
  EXPECT_TRUE(detector) << name << ": " << error;
  return detector;
}

struct Case {
  std::string name;
  std::string edge_operator;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name << "/" << c.edge_operator; }

class EveryDetector : public ::testing::TestWithParam<Case> {};

void ExpectFourSides(const Case& c, double angle_deg, double noise_sigma) {
  const auto corners = RotatedRectangle({320, 240}, 260, 170, angle_deg);
  const cv::Mat image = RenderPolygon({640, 480}, corners, 200, 40, noise_sigma, 7);
  auto detector = Make(c.name, c.edge_operator);
  ASSERT_TRUE(detector);
  const auto segments = detector->Detect(image);
  const Vector2 centre(320, 240);
  for (int i = 0; i < 4; ++i) {
    const Vector2 a = corners[i], b = corners[(i + 1) % 4];
    const Segment* s = FindSide(segments, a, b, 1.0, 1.0);
    ASSERT_NE(s, nullptr) << c.name << "/" << c.edge_operator << " side " << i << " at " << angle_deg
                          << " deg, noise " << noise_sigma << ", " << segments.size() << " segments";
    // Bright inside: the gradient (dark to bright) points into the rectangle.
    const Vector2 mid = 0.5 * (a + b);
    const Vector2 inward = (centre - mid).normalized();
    const Vector2 g(std::cos(s->gradient_angle), std::sin(s->gradient_angle));
    EXPECT_GT(g.dot(inward), std::cos(Deg2Rad(10))) << c.name << " side " << i;
    // A 160 gray-level step spreads over about two pixels.
    EXPECT_GT(s->gradient_magnitude, 40) << c.name << " side " << i;
    EXPECT_LT(s->gradient_magnitude, 161) << c.name << " side " << i;
    EXPECT_NEAR(s->length, (s->p2 - s->p1).norm(), 1e-9);
    EXPECT_NEAR(s->direction.norm(), 1.0, 1e-9);
  }
}

TEST_P(EveryDetector, RecoversTheSidesOfAnAxisAlignedRectangle) { ExpectFourSides(GetParam(), 0, 0); }
TEST_P(EveryDetector, RecoversTheSidesOfATiltedRectangle) { ExpectFourSides(GetParam(), 17, 0); }
TEST_P(EveryDetector, RecoversTheSidesUnderNoise) { ExpectFourSides(GetParam(), -31, 6); }

TEST_P(EveryDetector, BlackAndUniformImagesGiveNoSegment) {
  auto detector = Make(GetParam().name, GetParam().edge_operator);
  ASSERT_TRUE(detector);
  EXPECT_TRUE(detector->Detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))).empty());
  EXPECT_TRUE(detector->Detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))).empty());
}

TEST_P(EveryDetector, TinyOddAndWrongImagesDoNotCrash) {
  auto detector = Make(GetParam().name, GetParam().edge_operator);
  ASSERT_TRUE(detector);
  EXPECT_TRUE(detector->Detect(cv::Mat()).empty());
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(2, 2), cv::Size(3, 3), cv::Size(1, 200),
                              cv::Size(200, 1), cv::Size(7, 5), cv::Size(33, 17)}) {
    cv::Mat noise(size, CV_8UC1);
    cv::theRNG().state = 3;
    cv::randu(noise, 0, 256);
    for (const auto& s : detector->Detect(noise)) {
      EXPECT_TRUE(s.p1.allFinite() && s.p2.allFinite());
      EXPECT_GE(s.length, DetectorOptions{}.min_length_px);
    }
  }
  // Types other than 8-bit gray or BGR give nothing, whatever their content.
  const auto corners = RotatedRectangle({100, 80}, 120, 90, 5);
  const cv::Mat gray = RenderPolygon({200, 160}, corners, 220, 20, 0, 1);
  cv::Mat as_float, as_short, as_bgra;
  gray.convertTo(as_float, CV_32F);
  gray.convertTo(as_short, CV_16U);
  cv::cvtColor(gray, as_bgra, cv::COLOR_GRAY2BGRA);
  EXPECT_TRUE(detector->Detect(as_float).empty());
  EXPECT_TRUE(detector->Detect(as_short).empty());
  EXPECT_TRUE(detector->Detect(as_bgra).empty());
}

TEST_P(EveryDetector, ColourImageGivesTheSameSegmentsAsGray) {
  auto detector = Make(GetParam().name, GetParam().edge_operator);
  ASSERT_TRUE(detector);
  const cv::Mat gray = RenderPolygon({320, 240}, RotatedRectangle({160, 120}, 150, 100, 9), 210, 30, 0, 1);
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  const auto a = detector->Detect(gray), b = detector->Detect(bgr);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 4u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR((a[i].p1 - b[i].p1).norm(), 0, 1e-6);
}

TEST_P(EveryDetector, LeavesTheInputImageUntouchedAndIsRepeatable) {
  auto detector = Make(GetParam().name, GetParam().edge_operator);
  ASSERT_TRUE(detector);
  const cv::Mat image = RenderPolygon({320, 240}, RotatedRectangle({160, 120}, 150, 100, 21), 190, 50, 5, 4);
  const cv::Mat copy = image.clone();
  const auto first = detector->Detect(image);
  EXPECT_EQ(cv::norm(image, copy, cv::NORM_INF), 0);
  const auto second = detector->Detect(image);
  ASSERT_EQ(first.size(), second.size());
  for (size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].p1, second[i].p1);
    EXPECT_EQ(first[i].gradient_magnitude, second[i].gradient_magnitude);
  }
}

TEST_P(EveryDetector, MinLengthFilters) {
  DetectorOptions options;
  options.name = GetParam().name;
  options.edge_operator = GetParam().edge_operator;
  options.min_length_px = 120;
  std::string error;
  auto detector = MakeDetector(options, &error);
  ASSERT_TRUE(detector) << error;
  // Sides of 260 and 100 px: only the long ones may survive.
  const cv::Mat image = RenderPolygon({640, 480}, RotatedRectangle({320, 240}, 260, 100, 3), 200, 40, 0, 1);
  const auto segments = detector->Detect(image);
  EXPECT_FALSE(segments.empty());
  for (const auto& s : segments) EXPECT_GE(s.length, 120);
}

INSTANTIATE_TEST_SUITE_P(Detectors, EveryDetector,
                         ::testing::Values(Case{"chain", "canny"}, Case{"chain", "deriche"},
                                           Case{"lsd", "canny"}, Case{"edlines", "canny"},
                                           Case{"fld", "canny"}),
                         [](const auto& info) { return info.param.name + "_" + info.param.edge_operator; });

TEST(MakeDetector, KnowsItsNamesAndRejectsOthers) {
  const auto names = DetectorNames();
  EXPECT_EQ(names, (std::vector<std::string>{"chain", "lsd", "edlines", "fld"}));
  EXPECT_NE(std::find(names.begin(), names.end(), DetectorOptions{}.name), names.end());
  DetectorOptions options;
  options.name = "hough";
  std::string error;
  EXPECT_EQ(MakeDetector(options, &error), nullptr);
  EXPECT_NE(error.find("hough"), std::string::npos) << error;
  options.name = "chain";
  options.edge_operator = "sobel-ish";
  error.clear();
  EXPECT_EQ(MakeDetector(options, &error), nullptr);
  EXPECT_NE(error.find("sobel-ish"), std::string::npos) << error;
  options.edge_operator = "canny";
  options.split_tolerance_px = 0;
  EXPECT_EQ(MakeDetector(options, &error), nullptr);
}

TEST(MeasureGradients, VerticalStepGivesExactAngleAndMagnitude) {
  cv::Mat image(100, 100, CV_8UC1, cv::Scalar(0));
  image.colRange(50, 100).setTo(cv::Scalar(100));  // dark left, bright right
  std::vector<Segment> segments(2);
  segments[0].p1 = {49.5, 10};
  segments[0].p2 = {49.5, 90};
  segments[1].p1 = {49.2, 90};  // reversed and a bit off the edge: same gradient
  segments[1].p2 = {49.2, 10};
  for (auto& s : segments) UpdateGeometry(&s);
  MeasureGradients(image, &segments);
  for (const auto& s : segments) {
    EXPECT_NEAR(s.gradient_angle, 0, 1e-12);
    // Sobel of a 100 step is 400 on both pixels beside it; /8 = 50 gray levels per pixel.
    EXPECT_NEAR(s.gradient_magnitude, 50, 1e-12);
  }
  cv::Mat flipped = 100 - image;  // bright left: gradient points to -x
  MeasureGradients(flipped, &segments);
  EXPECT_NEAR(std::abs(segments[0].gradient_angle), kPi, 1e-12);
  // Horizontal step, bright below: +y (image rows grow downwards).
  cv::Mat horizontal(100, 100, CV_8UC1, cv::Scalar(0));
  horizontal.rowRange(50, 100).setTo(cv::Scalar(100));
  std::vector<Segment> h(1);
  h[0].p1 = {10, 49.5};
  h[0].p2 = {90, 49.5};
  UpdateGeometry(&h[0]);
  MeasureGradients(horizontal, &h);
  EXPECT_NEAR(h[0].gradient_angle, kPi / 2, 1e-12);
  EXPECT_NEAR(h[0].gradient_magnitude, 50, 1e-12);
}

TEST(MeasureGradients, SegmentsAtTheBorderOrOutsideAreSafe) {
  cv::Mat image(20, 20, CV_8UC1, cv::Scalar(7));
  std::vector<Segment> segments(2);
  segments[0].p1 = {0, 0};
  segments[0].p2 = {19, 0};
  segments[1].p1 = {-50, -50};
  segments[1].p2 = {-40, -60};
  for (auto& s : segments) UpdateGeometry(&s);
  MeasureGradients(image, &segments);
  EXPECT_EQ(segments[0].gradient_magnitude, 0);
  EXPECT_EQ(segments[1].gradient_magnitude, 0);
}

Segment Seg(double x1, double y1, double x2, double y2) {
  Segment s;
  s.p1 = {x1, y1};
  s.p2 = {x2, y2};
  UpdateGeometry(&s);
  return s;
}

TEST(CoveredFraction, UnionOfParallelNearbySegments) {
  const Vector2 a(0, 0), b(100, 0);
  EXPECT_DOUBLE_EQ(CoveredFraction(a, b, {}), 0);
  EXPECT_DOUBLE_EQ(CoveredFraction(a, b, {Seg(-10, 1, 40, 1)}), 0.4);
  // Overlaps count once; pieces beyond the ends are clipped; direction does not matter.
  EXPECT_DOUBLE_EQ(CoveredFraction(a, b, {Seg(-10, 1, 40, 1), Seg(60, -1, 30, -1), Seg(90, 0, 130, 0)}), 0.7);
  // Too far (2.5 px), or tilted beyond 3 degrees (ends 2 px off but 5 degrees): not on the line.
  EXPECT_DOUBLE_EQ(CoveredFraction(a, b, {Seg(0, 2.5, 100, 2.5)}), 0);
  const double t = std::tan(Deg2Rad(5));
  EXPECT_DOUBLE_EQ(CoveredFraction(a, b, {Seg(40, -1.9, 40 + 40, -1.9 + 40 * t)}), 0);
  EXPECT_DOUBLE_EQ(CoveredFraction(a, a, {Seg(0, 0, 10, 0)}), 0);
}

TEST(Segment, UpdateGeometry) {
  Segment s;
  s.p1 = {1, 2};
  s.p2 = {4, 6};
  UpdateGeometry(&s);
  EXPECT_DOUBLE_EQ(s.length, 5);
  EXPECT_TRUE(s.direction.isApprox(Vector2(0.6, 0.8)));
  s.p2 = s.p1;
  UpdateGeometry(&s);
  EXPECT_EQ(s.length, 0);
  EXPECT_TRUE(s.direction.allFinite());
}

}  // namespace
}  // namespace ulysse
