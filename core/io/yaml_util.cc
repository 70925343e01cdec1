#include "core/io/yaml_util.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace ulysse::io {

YAML::Node LoadYamlFile(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(file + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  // "%YAML:1.0" is OpenCV's spelling of the directive; yaml-cpp wants
  // "%YAML 1.x". Blank the line (keeping the newline) rather than rewrite it.
  if (text.rfind("%YAML:", 0) == 0) {
    const size_t eol = text.find('\n');
    text.replace(0, eol == std::string::npos ? text.size() : eol, "");
  }
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ErrorAt(file, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
}

int LineOf(const YAML::Node& node) {
  if (!node.IsDefined()) return 1;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 1 : mark.line + 1;
}

int KeyLine(const YAML::Node& map, const std::string& key) {
  if (map.IsMap()) {
    for (const auto& item : map) {
      if (item.first.IsScalar() && item.first.Scalar() == key) return LineOf(item.first);
    }
  }
  return LineOf(map);
}

Error ErrorAtNode(const std::string& file, const YAML::Node& node, const std::string& message) {
  return ErrorAt(file, LineOf(node), message);
}

YAML::Node Require(const std::string& file, const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) throw ErrorAtNode(file, map, "expected a map with key '" + key + "'");
  YAML::Node value = map[key];
  if (!value.IsDefined() || value.IsNull()) {
    throw ErrorAtNode(file, map, "missing key '" + key + "'");
  }
  return value;
}

double ReadDouble(const std::string& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) throw ErrorAtNode(file, node, "'" + what + "' must be a number");
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw ErrorAtNode(file, node, "'" + what + "' must be a number, got '" + node.Scalar() + "'");
  }
}

int ReadInt(const std::string& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) throw ErrorAtNode(file, node, "'" + what + "' must be an integer");
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    throw ErrorAtNode(file, node,
                      "'" + what + "' must be an integer, got '" + node.Scalar() + "'");
  }
}

std::string ReadString(const std::string& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) throw ErrorAtNode(file, node, "'" + what + "' must be a string");
  return node.Scalar();
}

std::vector<double> ReadFiniteDoubles(const std::string& file, const YAML::Node& node,
                                      const std::string& what, int expected_size) {
  if (!node.IsSequence()) {
    throw ErrorAtNode(file, node, "'" + what + "' must be a list of numbers");
  }
  if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size) {
    throw ErrorAtNode(file, node,
                      "'" + what + "' must have " + std::to_string(expected_size) +
                          " numbers, got " + std::to_string(node.size()));
  }
  std::vector<double> values;
  values.reserve(node.size());
  for (const YAML::Node& item : node) {
    const double v = ReadDouble(file, item, what);
    if (!std::isfinite(v)) throw ErrorAtNode(file, item, "'" + what + "' must be finite");
    values.push_back(v);
  }
  return values;
}

std::string FormatDouble(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace ulysse::io
