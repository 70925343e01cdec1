// Frame lists: "timestamp path" a line (the TUM RGB-D rgb.txt layout).
#include <cmath>
#include <limits>

#include "core/base/error.h"
#include "core/io/sequence.h"
#include "core/io/text_lines.h"
#include "core/io/yaml_util.h"

namespace ulysse {

std::vector<FrameRef> ReadFrameList(const std::filesystem::path& path,
                                    const std::filesystem::path& base_directory) {
  const std::string file = path.string();
  const std::filesystem::path base =
      base_directory.empty() ? std::filesystem::absolute(path).parent_path()
                             : std::filesystem::absolute(base_directory);
  std::vector<FrameRef> frames;
  double previous = -std::numeric_limits<double>::infinity();
  for (const io::DataLine& line : io::ReadDataLines(path)) {
    const std::string_view text = line.text;
    const size_t split = text.find_first_of(" \t");
    if (split == std::string_view::npos) {
      throw ErrorAt(file, line.number, "expected \"timestamp path\", got '" + line.text + "'");
    }
    const std::string_view stamp = text.substr(0, split);
    const auto timestamp = io::ParseDouble(stamp);
    if (!timestamp || !std::isfinite(*timestamp)) {
      throw ErrorAt(file, line.number,
                    "expected a finite timestamp, got '" + std::string(stamp) + "'");
    }
    if (!(*timestamp > previous)) {
      throw ErrorAt(file, line.number,
                    "timestamps must increase: " + std::string(stamp) + " follows " +
                        io::FormatDouble(previous));
    }
    previous = *timestamp;
    // The rest of the line is the path (it may contain spaces, not '#').
    std::string_view rest = text.substr(split);
    while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.remove_prefix(1);
    const std::filesystem::path relative{std::string(rest)};
    const std::filesystem::path resolved = (base / relative).lexically_normal();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(resolved, ec)) {
      throw ErrorAt(file, line.number, "no such image " + relative.string());
    }
    frames.push_back({*timestamp, resolved});
  }
  return frames;
}

}  // namespace ulysse
