#pragma once
// The one exception type of core: thrown by loaders and parsers, with a message
// that says what was wrong and where ("model.cao:12: expected 3 coordinates").
// Per-frame processing never throws; it returns statuses.
#include <stdexcept>
#include <string>

namespace ulysse {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// "file:line: message"
inline Error ErrorAt(const std::string& file, int line, const std::string& message) {
  return Error(file + ":" + std::to_string(line) + ": " + message);
}

}  // namespace ulysse
