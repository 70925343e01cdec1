// The renderer draws edges where the model projects, deterministically, and
// puts them where the camera's distortion says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "core/scene/model_loader.h"
#include "core/scene/visibility.h"
#include "sim/clutter.h"
#include "sim/planar_path.h"
#include "sim/renderer.h"
#include "sim/site.h"

namespace ulysse::sim {
namespace {

const std::filesystem::path kAirlock = std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / "airlock";

double GrayAt(const cv::Mat& image, const Vector2& p) {
  const int x = std::clamp(static_cast<int>(std::lround(p.x())), 0, image.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y())), 0, image.rows - 1);
  return image.at<unsigned char>(y, x);
}

// Share of visible model edges whose midpoint shows a gray step across the
// edge; `use_distortion` false looks at the ideal (wrong) place instead.
double EdgeHitRate(const SiteModel& model, const Camera& camera, const Rigid3& cam_from_world,
                   const cv::Mat& image, bool use_distortion, double min_step, int* n_edges) {
  VisibilityOptions vis;
  vis.min_length_px = 40;
  int hits = 0, n = 0;
  for (const VisibleEdge& e : VisibleEdges(model, camera, cam_from_world, vis)) {
    for (double s : {0.3, 0.5, 0.7}) {
      const Vector2 ideal = e.p1 + s * (e.p2 - e.p1);
      const Vector2 dir = (e.p2 - e.p1).normalized();
      const Vector2 normal(-dir.y(), dir.x());
      auto place = [&](const Vector2& q) { return use_distortion ? camera.Distort(q) : q; };
      const Vector2 at = place(ideal);
      if (!camera.InImage(at, -5)) continue;
      ++n;
      // The largest step over a few pixels across the edge.
      double best = 0;
      for (int off = -2; off <= 2; ++off) {
        const Vector2 c = ideal + off * 0.5 * normal;
        best = std::max(best, std::abs(GrayAt(image, place(c + 2 * normal)) - GrayAt(image, place(c - 2 * normal))));
      }
      if (best >= min_step) ++hits;
    }
  }
  *n_edges = n;
  return n > 0 ? static_cast<double>(hits) / n : 0.0;
}

class AirlockRender : public ::testing::Test {
 protected:
  void SetUp() override {
    site_ = LoadSite(kAirlock);
    model_ = LoadCao(site_.model_path);
    scene_ = LoadCao(site_.scene_path);
    world_from_cam_ = WorldFromCam(site_.waypoints[1], site_.mount);
  }
  Site site_;
  SiteModel model_, scene_;
  Rigid3 world_from_cam_;
};

TEST_F(AirlockRender, ImageHasTheCameraSizeAndUsesTheGrayRange) {
  const Renderer renderer(scene_, site_.camera, site_.render);
  const cv::Mat image = renderer.Render(world_from_cam_.Inverse());
  ASSERT_EQ(image.type(), CV_8UC1);
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 480);
  double lo = 0, hi = 0;
  cv::minMaxLoc(image, &lo, &hi);
  EXPECT_GT(hi - lo, 80) << "the faces should span a good part of the gray range";
}

TEST_F(AirlockRender, GrayStepsLieOnProjectedModelEdges) {
  RenderOptions options = site_.render;
  options.noise_sigma = 0;
  const Renderer renderer(scene_, site_.camera, options);
  const Rigid3 cam_from_world = world_from_cam_.Inverse();
  const cv::Mat image = renderer.Render(cam_from_world);
  int n = 0;
  const double on_edges = EdgeHitRate(model_, site_.camera, cam_from_world, image, true, 10, &n);
  ASSERT_GE(n, 20) << "too few visible model edge samples";
  EXPECT_GT(on_edges, 0.7);

  // The same test a few pixels away from every edge finds far fewer steps.
  Rigid3 shifted = cam_from_world;
  shifted.translation += Vector3(0.04, 0.03, 0);  // ~ 7 px at 3 m
  int n_off = 0;
  const double off_edges = EdgeHitRate(model_, site_.camera, shifted, image, true, 10, &n_off);
  EXPECT_LT(off_edges, on_edges - 0.3);
}

TEST_F(AirlockRender, StrongDistortionMovesEdgesWhereTheCameraModelSays) {
  Camera camera = site_.camera;
  camera.distortion = {-0.25, 0.06, 0, 0, 0};
  RenderOptions options = site_.render;
  options.noise_sigma = 0;
  const Renderer renderer(scene_, camera, options);
  const Rigid3 cam_from_world = world_from_cam_.Inverse();
  const cv::Mat image = renderer.Render(cam_from_world);
  int n = 0, n_ideal = 0;
  const double distorted = EdgeHitRate(model_, camera, cam_from_world, image, true, 10, &n);
  const double ideal = EdgeHitRate(model_, camera, cam_from_world, image, false, 10, &n_ideal);
  ASSERT_GE(n, 20);
  EXPECT_GT(distorted, 0.7);
  EXPECT_LT(ideal, distorted - 0.2) << "edges at their undistorted places should mostly miss";
}

TEST_F(AirlockRender, DeterministicInSeedAndFrame) {
  const Rigid3 cam_from_world = world_from_cam_.Inverse();
  const Renderer a(scene_, site_.camera, site_.render);
  const Renderer b(scene_, site_.camera, site_.render);
  const cv::Mat a3 = a.Render(cam_from_world, 3);
  EXPECT_EQ(cv::norm(a3, b.Render(cam_from_world, 3), cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a3, a.Render(cam_from_world, 4), cv::NORM_L1), 0) << "sensor noise changes per frame";
  RenderOptions other = site_.render;
  other.seed = 2;
  const Renderer c(scene_, site_.camera, other);
  EXPECT_GT(cv::norm(a3, c.Render(cam_from_world, 3), cv::NORM_L1), 0);
}

TEST_F(AirlockRender, OptionsDarkenBlurAndNoise) {
  RenderOptions clean = site_.render;
  clean.noise_sigma = 0;
  clean.blur_sigma_px = 0;
  const Rigid3 cam_from_world = world_from_cam_.Inverse();
  const cv::Mat base = Renderer(scene_, site_.camera, clean).Render(cam_from_world);
  RenderOptions dark = clean;
  dark.light_factor = 0.5;
  const cv::Mat dim = Renderer(scene_, site_.camera, dark).Render(cam_from_world);
  EXPECT_NEAR(cv::mean(dim)[0], 0.5 * cv::mean(base)[0], 2.0);
  RenderOptions noisy = clean;
  noisy.noise_sigma = 6;
  const cv::Mat with_noise = Renderer(scene_, site_.camera, noisy).Render(cam_from_world);
  cv::Mat diff;
  cv::subtract(with_noise, base, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(diff, mean, stddev);
  EXPECT_NEAR(stddev[0], 6.0, 1.0);
  RenderOptions blurred = clean;
  blurred.blur_sigma_px = 2.0;
  const cv::Mat soft = Renderer(scene_, site_.camera, blurred).Render(cam_from_world);
  cv::Mat gx_base, gx_soft;
  cv::Sobel(base, gx_base, CV_32F, 1, 0);
  cv::Sobel(soft, gx_soft, CV_32F, 1, 0);
  EXPECT_LT(cv::norm(gx_soft, cv::NORM_L2), 0.8 * cv::norm(gx_base, cv::NORM_L2));
}

TEST(Clutter, BoxesStayInTheirRegionAndFollowTheDensity) {
  SiteModel scene;
  ClutterRegion region;
  region.min = Vector3(0, 0, 0);
  region.max = Vector3(2, 1, 2);
  region.count = 3;
  EXPECT_EQ(AddClutter(&scene, {region}, 2.0, 5), 6);
  EXPECT_EQ(scene.faces.size(), 36u);
  for (const Vector3& v : scene.vertices) {
    // Yaw may swing a corner slightly out; the centre and height stay in.
    EXPECT_GE(v.y(), -1e-9);
    EXPECT_LE(v.y(), 1.0 + 1e-9);
  }
  SiteModel none;
  EXPECT_EQ(AddClutter(&none, {region}, 0.0, 5), 0);
  for (const ModelFace& f : scene.faces) EXPECT_NEAR(f.normal.norm(), 1.0, 1e-9);
}

}  // namespace
}  // namespace ulysse::sim
