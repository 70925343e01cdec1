// Camera files: OpenCV FileStorage YAML or ROS camera_info YAML. Both spell
// the intrinsics as image_width, image_height, camera_matrix and
// distortion_coefficients, each matrix a map {rows, cols, data} (OpenCV adds
// the tag !!opencv-matrix and `dt`), so one reader serves both.
#include <cmath>
#include <fstream>

#include "core/base/error.h"
#include "core/io/sequence.h"
#include "core/io/yaml_util.h"

namespace ulysse {
namespace {

struct MatrixData {
  int rows = 0, cols = 0;
  std::vector<double> data;
};

MatrixData ReadMatrix(const std::string& file, const YAML::Node& root, const std::string& key) {
  const YAML::Node node = io::Require(file, root, key);
  const int line = io::KeyLine(root, key);
  if (!node.IsMap()) throw ErrorAt(file, line, "'" + key + "' must be a map {rows, cols, data}");
  MatrixData m;
  m.rows = io::ReadInt(file, io::Require(file, node, "rows"), key + ".rows");
  m.cols = io::ReadInt(file, io::Require(file, node, "cols"), key + ".cols");
  const YAML::Node data = io::Require(file, node, "data");
  if (m.rows <= 0 || m.cols <= 0) {
    throw ErrorAt(file, line, "'" + key + "' must have positive rows and cols");
  }
  m.data = io::ReadFiniteDoubles(file, data, key + ".data", m.rows * m.cols);
  return m;
}

// Distortion with 4 (k3 = 0), 5, or 8 coefficients whose rational terms
// k4..k6 are zero; the camera model has no room for anything else.
std::array<double, 5> ReadDistortion(const std::string& file, const YAML::Node& root) {
  std::array<double, 5> d{0, 0, 0, 0, 0};
  if (const YAML::Node model = root["distortion_model"]; model.IsDefined() && !model.IsNull()) {
    const std::string name = io::ReadString(file, model, "distortion_model");
    if (name != "plumb_bob" && name != "rational_polynomial") {
      throw io::ErrorAtNode(file, model,
                            "distortion_model must be plumb_bob (or rational_polynomial with "
                            "k4 = k5 = k6 = 0), got '" + name + "'");
    }
  }
  const YAML::Node node = root["distortion_coefficients"];
  if (!node.IsDefined() || node.IsNull()) return d;  // no distortion given: a pinhole camera
  const MatrixData m = ReadMatrix(file, root, "distortion_coefficients");
  const int line = io::KeyLine(root, "distortion_coefficients");
  if (m.rows != 1 && m.cols != 1) {
    throw ErrorAt(file, line, "distortion_coefficients must be a vector (1xN or Nx1)");
  }
  const size_t n = m.data.size();
  if (n == 8) {
    if (m.data[5] != 0 || m.data[6] != 0 || m.data[7] != 0) {
      throw ErrorAt(file, line,
                    "distortion_coefficients: 8 coefficients are accepted only with "
                            "k4 = k5 = k6 = 0 (the rational model is not supported)");
    }
  } else if (n != 4 && n != 5) {
    throw ErrorAt(file, line,
                  "distortion_coefficients must have 4 (k1 k2 p1 p2) or 5 (k1 k2 p1 p2 "
                          "k3) coefficients, got " + std::to_string(n));
  }
  for (size_t i = 0; i < std::min<size_t>(n, 5); ++i) d[i] = m.data[i];
  return d;
}

}  // namespace

Camera LoadCamera(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = io::LoadYamlFile(path);
  if (!root.IsMap()) throw io::ErrorAtNode(file, root, "expected a camera (a YAML map)");
  Camera camera;
  camera.width = io::ReadInt(file, io::Require(file, root, "image_width"), "image_width");
  camera.height = io::ReadInt(file, io::Require(file, root, "image_height"), "image_height");
  if (camera.width <= 0) throw io::ErrorAtNode(file, root["image_width"], "image_width must be > 0");
  if (camera.height <= 0) throw io::ErrorAtNode(file, root["image_height"], "image_height must be > 0");
  const MatrixData k = ReadMatrix(file, root, "camera_matrix");
  const int k_line = io::KeyLine(root, "camera_matrix");
  if (k.rows != 3 || k.cols != 3) {
    throw ErrorAt(file, k_line, "camera_matrix must be 3x3, got " + std::to_string(k.rows) +
                                            "x" + std::to_string(k.cols));
  }
  const auto& a = k.data;
  if (a[1] != 0 || a[3] != 0 || a[6] != 0 || a[7] != 0 || a[8] != 1) {
    throw ErrorAt(file, k_line,
                          "camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  camera.fx = a[0];
  camera.cx = a[2];
  camera.fy = a[4];
  camera.cy = a[5];
  camera.distortion = ReadDistortion(file, root);
  if (const auto why = camera.Validate()) {
    throw ErrorAt(file, k_line, "invalid camera: " + *why);
  }
  return camera;
}

void SaveCamera(const Camera& camera, const std::filesystem::path& path) {
  if (const auto why = camera.Validate()) throw Error(path.string() + ": invalid camera: " + *why);
  // cv::FileStorage wants real numbers to look real ("700." rather than "700").
  auto real = [](double v) {
    std::string s = io::FormatDouble(v);
    if (s.find_first_of(".eEn") == std::string::npos) s += '.';
    return s;
  };
  std::ofstream out(path);
  if (!out) throw Error(path.string() + ": cannot write file");
  const auto& d = camera.distortion;
  out << "%YAML:1.0\n---\n"
      << "image_width: " << camera.width << "\n"
      << "image_height: " << camera.height << "\n"
      << "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
      << real(camera.fx) << ", 0., " << real(camera.cx) << ", 0., " << real(camera.fy) << ", "
      << real(camera.cy) << ", 0., 0., 1. ]\n"
      << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ "
      << real(d[0]) << ", " << real(d[1]) << ", " << real(d[2]) << ", " << real(d[3]) << ", "
      << real(d[4]) << " ]\n";
  if (!out) throw Error(path.string() + ": write failed");
}

}  // namespace ulysse
