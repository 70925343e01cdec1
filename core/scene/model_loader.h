#pragma once
// Site model loaders. Each throws ulysse::Error with "file:line: ..." on a
// malformed file. Unsupported features (cylinders, circles) are kept as
// warnings in SiteModel::warnings, never dropped silently.
#include <filesystem>
#include <map>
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
// By extension (.cao or .obj, case-insensitive); another extension is an Error.
SiteModel LoadSiteModel(const std::filesystem::path& path);

// The same .cao parser over files held in memory (e.g. uploaded by a client):
// `files` maps a path ("site/main.cao", "site/parts/door.cao") to its text;
// load("parts/door.cao") in "site/main.cao" names "site/parts/door.cao".
// Global point order (also for LoadCao): the main file's points first, in file
// order (so its .cao indices are the model's vertex indices), then each
// load(...) in the order written, each included file contributing its own
// points then, recursively, those of its own includes (depth first).
SiteModel LoadCaoFromFiles(const std::map<std::string, std::string>& files,
                           const std::string& main_file);
// The .obj parser over text in memory; `name` is used in error messages.
SiteModel LoadObjFromString(const std::string& text, const std::string& name,
                            const ObjOptions& options = {});

}  // namespace ulysse
