#pragma once
// Internal helpers of core/io: line-oriented text files (frame lists, TUM
// trajectories) where '#' starts a comment, to the end of the line, and blank
// lines are skipped.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ulysse::io {

struct DataLine {
  int number = 0;    // 1-based line number in the file
  std::string text;  // comment removed, trimmed, never empty
};

// Throws ulysse::Error "file: cannot open file".
std::vector<DataLine> ReadDataLines(const std::filesystem::path& path);

std::vector<std::string_view> SplitWhitespace(std::string_view text);
// The whole token as a double (no trailing characters), or nothing.
std::optional<double> ParseDouble(std::string_view token);

}  // namespace ulysse::io
