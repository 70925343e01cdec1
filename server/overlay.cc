#include "server/overlay.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>

#include "core/tracking/integrity_text.h"
#include "core/viz/overlay.h"
#include "server/convert.h"

namespace ulysse::server {

std::string RenderOverlayPng(const cv::Mat& gray, const SiteModel& model, const Camera& camera,
                             const v1::Localization& r) {
  cv::Mat canvas = ToBgr(gray, cv::Size(camera.width, camera.height));
  const auto& q = r.world_from_cam().rotation();
  const auto& t = r.world_from_cam().translation();
  const Rigid3 world_from_cam(Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()), Vector3(t.x(), t.y(), t.z()));
  DrawModel(&canvas, model, camera, world_from_cam.Inverse());
  std::vector<Segment> matched;
  for (const auto& m : r.matched()) {
    Segment s;
    s.p1 = Vector2(m.s1().x(), m.s1().y());
    s.p2 = Vector2(m.s2().x(), m.s2().y());
    UpdateGeometry(&s);
    matched.push_back(s);
  }
  DrawIdealSegments(&canvas, camera, matched);
  char line[160];
  std::snprintf(line, sizeof(line), "%s  seq %lld  %d matches  %.2f px",
                v1::TrackStatus_Name(r.status()).c_str(), static_cast<long long>(r.sequence()),
                r.matched_size(), r.mean_error_px());
  Attitude a;
  a.rx_deg = r.attitude().rx_deg();
  a.ry_deg = r.attitude().ry_deg();
  a.rz_deg = r.attitude().rz_deg();
  a.tx = r.attitude().tx();
  a.ty = r.attitude().ty();
  a.tz = r.attitude().tz();
  std::vector<std::string> lines{r.session_id(), line, AttitudeText(a)};
  if (r.status() == v1::TRACK_STATUS_LOST && r.has_last_trusted_world_from_cam()) {
    lines.push_back(LastTrustedText(r.last_trusted_age_frames(),
                                    r.last_trusted_age_s() > 0 ? r.last_trusted_age_s() : std::nan("")));
  }
  if (r.localizing()) lines.push_back("localizing: a global localization runs for this robot");
  if (const std::string figures = IntegrityText(ToIntegrityFigures(r.integrity())); !figures.empty()) {
    lines.push_back(figures);
  }
  if (!r.reason().empty()) lines.push_back(r.reason());
  DrawTextLines(&canvas, lines);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", canvas, png)) return {};
  return std::string(png.begin(), png.end());
}

}  // namespace ulysse::server
