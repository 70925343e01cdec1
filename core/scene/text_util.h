#pragma once
// Internal helpers of core/scene's loaders: splitting model files into
// numbered lines and tokens, and strict number parsing (a token is a number
// only if all of it is; NaN and infinities are rejected).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ulysse::scene {

struct TextLine {
  int number = 0;    // 1-based line number in the file
  std::string text;  // comment removed, trimmed, never empty
};

// Splits `text` into lines ('\n', a trailing '\r' dropped), removes what
// follows `comment` (outside double quotes) and keeps the non-empty lines.
// `last_line` receives the number of the file's last line (for "end of file").
std::vector<TextLine> SplitLines(const std::string& text, char comment, int* last_line);

// Whitespace-separated tokens; a double-quoted run ("a b") stays in one token.
std::vector<std::string> Tokenize(std::string_view text);

std::string_view Trim(std::string_view text);

// The whole token as a finite double / an int, or nothing.
std::optional<double> ParseFiniteDouble(std::string_view token);
std::optional<long long> ParseInteger(std::string_view token);

}  // namespace ulysse::scene
