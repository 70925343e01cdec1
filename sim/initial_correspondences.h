#pragma once
// The "manual" first-frame correspondences of a synthetic run, as an operator
// would click them: long model edges, well spread over the image, really
// visible in the rendered scene (not hidden by clutter or by what the model
// lacks, and with contrast), given as segments in the distorted image.
#include <cstdint>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/sequence.h"
#include "core/scene/site_model.h"
#include "sim/renderer.h"

namespace ulysse::sim {

struct InitialCorrespondenceOptions {
  int count = 8;               // wanted (fewer when fewer qualify)
  double min_length_px = 50;   // of the visible piece, in the image
  double noise_px = 0.5;       // Gaussian noise on each endpoint coordinate
  double border_px = 3;        // endpoints stay this far inside the image
  double min_contrast = 12;    // mean gray difference across the edge (0..255)
  std::uint64_t seed = 1;
};

// `buffers` is the render of the scene at `cam_from_world` (its depth tells
// what hides a model edge, its image the contrast).
std::vector<Correspondence> SelectInitialCorrespondences(const SiteModel& model, const Camera& camera,
                                                         const Rigid3& cam_from_world,
                                                         const RenderBuffers& buffers,
                                                         const InitialCorrespondenceOptions& options = {});

}  // namespace ulysse::sim
