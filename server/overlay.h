#pragma once
// The operator's picture of a frame: the model projected at the result's pose
// and the matched segments over the image, as PNG bytes.
#include <string>

#include <opencv2/core.hpp>

#include "core/geometry/camera.h"
#include "core/scene/site_model.h"
#include "ulysse/v1/localizer.pb.h"

namespace ulysse::server {

// Empty string when the PNG cannot be encoded.
std::string RenderOverlayPng(const cv::Mat& gray, const SiteModel& model, const Camera& camera,
                             const v1::Localization& result);

}  // namespace ulysse::server
