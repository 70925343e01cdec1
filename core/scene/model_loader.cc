#include "core/scene/model_loader.h"

#include <algorithm>
#include <cctype>

#include "core/base/error.h"

namespace ulysse {

SiteModel LoadSiteModel(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".cao") return LoadCao(path);
  if (ext == ".obj") return LoadObj(path);
  throw Error(path.string() + ": unknown model format '" + path.extension().string() +
              "' (expected .cao or .obj)");
}

}  // namespace ulysse
