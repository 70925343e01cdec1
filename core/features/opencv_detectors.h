#pragma once
// Detectors of OpenCV: LSD (imgproc), EDLines and FastLineDetector (ximgproc).
#include <memory>

#include "core/features/detector.h"

namespace ulysse {

std::unique_ptr<SegmentDetector> MakeLsdDetector(const DetectorOptions& options);
std::unique_ptr<SegmentDetector> MakeEdLinesDetector(const DetectorOptions& options);
std::unique_ptr<SegmentDetector> MakeFldDetector(const DetectorOptions& options);

// Whether cv::createLineSegmentDetector works in this OpenCV build (it threw
// "not implemented" in some 4.x releases for license reasons). Checked once.
bool LsdAvailable(std::string* why);

}  // namespace ulysse
