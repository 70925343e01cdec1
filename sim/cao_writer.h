#pragma once
// Writes a SiteModel as one flat ViSP .cao V1 file (no includes): its points
// in order, so a .cao point index is the model's vertex index, its faces as
// "faces from 3D points" and its free edges (bounding no face) as 3D lines.
#include <filesystem>

#include "core/scene/site_model.h"

namespace ulysse::sim {

// Throws ulysse::Error when the file cannot be written.
void WriteCao(const SiteModel& model, const std::filesystem::path& path);

}  // namespace ulysse::sim
