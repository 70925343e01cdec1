// TUM trajectory files: "timestamp tx ty tz qx qy qz qw", one pose a line.
#include <cmath>
#include <fstream>

#include "core/base/error.h"
#include "core/io/sequence.h"
#include "core/io/text_lines.h"
#include "core/io/yaml_util.h"

namespace ulysse {

std::vector<StampedPose> ReadTum(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::vector<StampedPose> poses;
  for (const io::DataLine& line : io::ReadDataLines(path)) {
    const auto tokens = io::SplitWhitespace(line.text);
    if (tokens.size() != 8) {
      throw ErrorAt(file, line.number,
                    "expected 8 numbers \"timestamp tx ty tz qx qy qz qw\", got " +
                        std::to_string(tokens.size()) + " fields");
    }
    double v[8];
    for (int i = 0; i < 8; ++i) {
      const auto value = io::ParseDouble(tokens[i]);
      if (!value || !std::isfinite(*value)) {
        throw ErrorAt(file, line.number,
                      "expected a finite number in field " + std::to_string(i + 1) + ", got '" +
                          std::string(tokens[i]) + "'");
      }
      v[i] = *value;
    }
    // Eigen's constructor order is (w, x, y, z); the file's is x y z w.
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-9) {
      throw ErrorAt(file, line.number, "quaternion (qx qy qz qw) has zero norm");
    }
    poses.push_back({v[0], Rigid3(q.normalized(), Vector3(v[1], v[2], v[3]))});
  }
  return poses;
}

const StampedPose* FindNearestPose(const std::vector<StampedPose>& poses, double timestamp,
                                   double tolerance_s) {
  const StampedPose* best = nullptr;
  double best_dt = tolerance_s;
  for (const StampedPose& p : poses) {
    const double dt = std::abs(p.timestamp - timestamp);
    if (dt <= best_dt) {
      best_dt = dt;
      best = &p;
    }
  }
  return best;
}

void WriteTum(const std::vector<StampedPose>& poses, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw Error(path.string() + ": cannot write file");
  out << "# timestamp tx ty tz qx qy qz qw (world_from_cam)\n";
  for (const StampedPose& p : poses) {
    const Eigen::Quaterniond& q = p.pose.rotation;
    const Vector3& t = p.pose.translation;
    // Shortest round-trip text: reads back bit-exact (17 significant digits at most).
    out << io::FormatDouble(p.timestamp) << ' ' << io::FormatDouble(t.x()) << ' '
        << io::FormatDouble(t.y()) << ' ' << io::FormatDouble(t.z()) << ' '
        << io::FormatDouble(q.x()) << ' ' << io::FormatDouble(q.y()) << ' '
        << io::FormatDouble(q.z()) << ' ' << io::FormatDouble(q.w()) << '\n';
  }
  if (!out) throw Error(path.string() + ": write failed");
}

}  // namespace ulysse
