// libFuzzer: the .cao parser over uploaded bytes. Any input must either parse
// or throw ulysse::Error; never crash, hang or read out of bounds. The input
// is split at the first NUL into a main file and one included part.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "core/base/error.h"
#include "core/scene/model_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t split = input.find('\0');
  std::map<std::string, std::string> files;
  files["main.cao"] = input.substr(0, split);
  if (split != std::string::npos) files["part.cao"] = input.substr(split + 1);
  try {
    ulysse::SiteModel model = ulysse::LoadCaoFromFiles(files, "main.cao");
    // Indices must be consistent for everything downstream.
    for (const auto& e : model.edges) {
      if (e.v1 < 0 || e.v2 < 0 || e.v1 >= static_cast<int>(model.vertices.size()) ||
          e.v2 >= static_cast<int>(model.vertices.size())) {
        __builtin_trap();
      }
    }
  } catch (const ulysse::Error&) {
  }
  return 0;
}
