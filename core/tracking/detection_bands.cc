#include "core/tracking/detection_bands.h"

#include <algorithm>
#include <cmath>

namespace ulysse {

double ProjectedSigmaPx(const Camera& camera, const Rigid3& world_from_cam, const Matrix6& covariance,
                        const Vector3& P, const Vector2& normal) {
  // The point in the camera, X = R^T (P - c), moved by a centre displacement
  // dc and a world rotation dtheta (R' = exp(dtheta) R): dX = -R^T dc + R^T [P - c]x dtheta.
  const Matrix3 Rt = world_from_cam.RotationMatrix().transpose();
  const Vector3 d = P - world_from_cam.translation;
  const Vector3 X = Rt * d;
  if (!(X.z() > 1e-9)) return 0;
  Eigen::Matrix<double, 3, 6> dX;
  dX.leftCols<3>() = -Rt;
  dX.rightCols<3>() = Rt * Skew(d);
  Eigen::Matrix<double, 2, 3> du;
  du << camera.fx / X.z(), 0, -camera.fx * X.x() / (X.z() * X.z()), 0, camera.fy / X.z(),
      -camera.fy * X.y() / (X.z() * X.z());
  const Eigen::Matrix<double, 1, 6> j = normal.transpose() * du * dX;
  const double variance = j * covariance * j.transpose();
  return variance > 0 && std::isfinite(variance) ? std::sqrt(variance) : 0;
}

DetectionBands MarkDetectionBands(const std::vector<VisibleEdge>& visible, const Camera& camera,
                                  const Rigid3& world_from_cam, const Matrix6& covariance, double match_distance_px,
                                  double observed_error_px, const DetectionBandOptions& options,
                                  DetectionMask* mask) {
  DetectionBands bands;
  mask->Reset(camera.width, camera.height, options.tile_px);
  const bool distorted = camera.HasDistortion();
  for (const VisibleEdge& piece : visible) {
    const Vector2 along = piece.p2 - piece.p1;
    const double length = along.norm();
    if (!(length > 0) || !std::isfinite(length)) continue;
    const Vector2 normal(-along.y() / length, along.x() / length);
    auto half_width = [&](const Vector3& P) {
      const double sigma = ProjectedSigmaPx(camera, world_from_cam, covariance, P, normal);
      double spread = options.sigma_scale * sigma;
      if (options.observed_error_scale > 0 && std::isfinite(observed_error_px)) {
        spread = std::min(spread, options.observed_error_scale * observed_error_px);
      }
      return std::max(options.min_half_width_px, match_distance_px + spread);
    };
    const double w1 = half_width(piece.P1), w2 = half_width(piece.P2);
    bands.max_half_width_px = std::max({bands.max_half_width_px, w1, w2});
    // Discs half their radius apart cover the band to 97 % of its width
    // between them (the tiles round it up).
    const double step_px = 0.5 * std::min(w1, w2);
    const int samples = std::max(1, static_cast<int>(std::ceil(length / step_px)));
    for (int i = 0; i <= samples; ++i) {
      const double t = static_cast<double>(i) / samples;
      const Vector2 ideal = piece.p1 + t * along;
      mask->MarkDisc(distorted ? camera.Distort(ideal) : ideal, w1 + t * (w2 - w1));
    }
  }
  mask->Finish();
  bands.coverage = mask->Coverage();
  return bands;
}

}  // namespace ulysse
