#pragma once
// Site model loaders. Each throws ulysse::Error with "file:line: ..." on a
// malformed file. Unsupported features (cylinders, circles) are kept as
// warnings in SiteModel::warnings, never dropped silently.
#include <filesystem>
#include <string>

#include "core/scene/site_model.h"

namespace ulysse {

struct ObjOptions {
  double crease_angle_deg = 30.0;  // dihedral angle above which a shared edge is an edge
};

// ViSP .cao V1 with load(...) includes resolved relative to the including file.
SiteModel LoadCao(const std::filesystem::path& path);
// Wavefront .obj: boundary edges and creases; coplanar triangle diagonals are not edges.
SiteModel LoadObj(const std::filesystem::path& path, const ObjOptions& options = {});
// By extension (.cao or .obj).
SiteModel LoadSiteModel(const std::filesystem::path& path);

}  // namespace ulysse
