#include "client/cli/cli_util.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/base/error.h"

namespace ulysse::cli {

Rigid3 ParsePose(const std::string& text, const std::string& flag) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw Error(flag + ": '" + item + "' is not a number (expected tx,ty,tz,qx,qy,qz,qw)");
    }
  }
  if (v.size() != 7) {
    throw Error(flag + ": expected 7 comma-separated numbers tx,ty,tz,qx,qy,qz,qw, got " +
                std::to_string(v.size()));
  }
  for (double x : v) {
    if (!std::isfinite(x)) throw Error(flag + ": numbers must be finite");
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (q.norm() < 1e-9) throw Error(flag + ": the quaternion has zero norm");
  return Rigid3(q.normalized(), Vector3(v[0], v[1], v[2]));
}

std::string FormatTum(double timestamp, const Rigid3& p) {
  char buf[256];
  const Eigen::Quaterniond& q = p.rotation;
  std::snprintf(buf, sizeof buf, "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f", timestamp,
                p.translation.x(), p.translation.y(), p.translation.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && std::isfinite(v) && v > 0) return "";
        } catch (const std::exception&) {
        }
        return "must be a positive number, got '" + text + "'";
      },
      "POSITIVE");
}

cv::Mat ReadGray(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw Error(path.string() + ": no such file");
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw Error(path.string() + ": not a readable image");
  return image;
}

void WritePng(const cv::Mat& image, const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot write image: " + e.what());
  }
  if (!ok) throw Error(path.string() + ": cannot write image");
}

}  // namespace ulysse::cli
