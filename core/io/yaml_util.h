#pragma once
// Internal helpers of core/io: YAML files read with yaml-cpp, and every
// failure turned into ulysse::Error "file:line: what was expected" (yaml-cpp
// marks are 0-based; lines here are 1-based).
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/base/error.h"

namespace ulysse::io {

// Parses a YAML file. An OpenCV FileStorage directive ("%YAML:1.0", which
// yaml-cpp rejects) is blanked so that line numbers stay those of the file.
YAML::Node LoadYamlFile(const std::filesystem::path& path);

// 1-based line of a node (1 when the node has no mark).
int LineOf(const YAML::Node& node);
// 1-based line of `key` in `map` (a block map's own mark is its first key's
// line, not the line of the key that names it); the map's line if absent.
int KeyLine(const YAML::Node& map, const std::string& key);
Error ErrorAtNode(const std::string& file, const YAML::Node& node, const std::string& message);

// A required key of a map: "file:line: missing key 'name'" (line of the map).
YAML::Node Require(const std::string& file, const YAML::Node& map, const std::string& key);
// Typed scalars, "file:line: 'what' must be a number, got 'x'" on failure.
double ReadDouble(const std::string& file, const YAML::Node& node, const std::string& what);
int ReadInt(const std::string& file, const YAML::Node& node, const std::string& what);
std::string ReadString(const std::string& file, const YAML::Node& node, const std::string& what);
// A flow or block sequence of numbers; `expected_size` < 0 accepts any size.
// Every value must be finite.
std::vector<double> ReadFiniteDoubles(const std::string& file, const YAML::Node& node,
                                      const std::string& what, int expected_size = -1);

// Shortest decimal text that reads back to exactly `value` (std::to_chars).
std::string FormatDouble(double value);

}  // namespace ulysse::io
