#include "sim/initial_correspondences.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/scene/edge_selection.h"
#include "core/scene/visibility.h"

namespace ulysse::sim {
namespace {

struct Candidate {
  int edge_id = -1;
  Vector2 a, b;  // image (distorted) pixels
  double length = 0;
};

double Sample(const cv::Mat& image, const Vector2& p) {
  const int x = std::clamp(static_cast<int>(std::lround(p.x())), 0, image.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y())), 0, image.rows - 1);
  return image.at<unsigned char>(y, x);
}

// The farthest depth around an ideal pixel: a model edge on a silhouette lies
// between its own face and what is behind it.
float MaxDepthAround(const RenderBuffers& buffers, const Vector2& ideal) {
  float best = 0;
  const double step = 1.0 / buffers.supersample;
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) best = std::max(best, buffers.DepthAt(ideal + Vector2(di * step, dj * step)));
  }
  return best;
}

}  // namespace

std::vector<Correspondence> SelectInitialCorrespondences(const SiteModel& model, const Camera& camera,
                                                         const Rigid3& cam_from_world,
                                                         const RenderBuffers& buffers,
                                                         const InitialCorrespondenceOptions& options) {
  VisibilityOptions vis;
  vis.image_margin_px = 0.25 * camera.width;  // the distorted image sees beyond the ideal rectangle
  const std::vector<VisibleEdge> pieces = VisibleEdges(model, camera, cam_from_world, vis);
  constexpr int kSamples = 60;
  std::vector<Candidate> candidates;
  for (const VisibleEdge& piece : pieces) {
    // The longest run of samples that are in the image, unhidden and contrasted.
    int best_start = -1, best_end = -1, start = -1;
    std::vector<Vector2> image_pts(kSamples + 1);
    const Vector2 dir_ideal = (piece.p2 - piece.p1).normalized();
    const Vector2 normal(-dir_ideal.y(), dir_ideal.x());
    for (int k = 0; k <= kSamples + 1; ++k) {
      bool ok = false;
      if (k <= kSamples) {
        const double s = static_cast<double>(k) / kSamples;
        const Vector3 P = piece.P1 + s * (piece.P2 - piece.P1);
        const Vector3 Pc = cam_from_world * P;
        if (Pc.z() > 0.05) {
          const Vector2 ideal = camera.ProjectIdeal(Pc);
          const Vector2 img = camera.Distort(ideal);
          image_pts[k] = img;
          const bool inside = camera.InImage(img, -options.border_px);
          const bool unhidden = Pc.z() <= MaxDepthAround(buffers, ideal) * 1.01 + 0.01;
          const double contrast = std::abs(Sample(buffers.image, camera.Distort(ideal + 3 * normal)) -
                                           Sample(buffers.image, camera.Distort(ideal - 3 * normal)));
          ok = inside && unhidden && contrast >= 0.5 * options.min_contrast;
        }
      }
      if (ok && start < 0) start = k;
      if (!ok && start >= 0) {
        if (best_start < 0 || k - 1 - start > best_end - best_start) {
          best_start = start;
          best_end = k - 1;
        }
        start = -1;
      }
    }
    if (best_start < 0 || best_end <= best_start) continue;
    // Contrast over the run (a mean, so one noisy sample does not decide).
    double contrast = 0;
    for (int k = best_start; k <= best_end; ++k) {
      const double s = static_cast<double>(k) / kSamples;
      const Vector2 ideal = camera.ProjectIdeal(cam_from_world * (piece.P1 + s * (piece.P2 - piece.P1)));
      contrast += std::abs(Sample(buffers.image, camera.Distort(ideal + 3 * normal)) -
                           Sample(buffers.image, camera.Distort(ideal - 3 * normal)));
    }
    contrast /= (best_end - best_start + 1);
    Candidate c{piece.edge_id, image_pts[best_start], image_pts[best_end], 0};
    c.length = (c.b - c.a).norm();
    if (c.length >= options.min_length_px && contrast >= options.min_contrast) candidates.push_back(c);
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& x, const Candidate& y) { return x.length > y.length; });

  // Long, spread, and along several 3D directions (parallel triplets are degenerate for M1).
  std::vector<EdgeCandidate> spread_candidates;
  for (const Candidate& c : candidates) {
    const ModelEdge& e = model.edges[c.edge_id];
    spread_candidates.push_back(
        {c.edge_id, c.a, c.b, (model.vertices[e.v2] - model.vertices[e.v1]).normalized()});
  }
  EdgeSelectionOptions selection;
  selection.count = options.count;
  std::vector<Candidate> chosen;
  for (int k : SelectSpreadEdges(spread_candidates, std::hypot(camera.width, camera.height), selection)) {
    chosen.push_back(candidates[k]);
  }

  std::mt19937_64 rng(options.seed * 0x9e3779b97f4a7c15ULL + 0x1417);
  std::normal_distribution<double> noise(0.0, options.noise_px);
  std::vector<Correspondence> out;
  for (const Candidate& c : chosen) {
    const ModelEdge& e = model.edges[c.edge_id];
    Correspondence k;
    k.point_i = e.v1;
    k.point_j = e.v2;
    k.s1 = c.a + Vector2(noise(rng), noise(rng));
    k.s2 = c.b + Vector2(noise(rng), noise(rng));
    out.push_back(k);
  }
  return out;
}

}  // namespace ulysse::sim
