#pragma once
// Small helpers shared by the CLI's commands.
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "core/geometry/rigid3.h"

namespace ulysse::cli {

// "tx,ty,tz,qx,qy,qz,qw" (TUM order). Throws ulysse::Error naming the flag.
Rigid3 ParsePose(const std::string& text, const std::string& flag);
// "tx ty tz qx qy qz qw" with full precision.
std::string FormatTum(double timestamp, const Rigid3& world_from_cam);
// A CLI11 check for numbers > 0 whose message is plain (CLI11's own
// PositiveNumber prints its range as a 300-digit number).
CLI::Validator Positive();
// Reads an image as 8-bit gray; throws ulysse::Error when it cannot.
cv::Mat ReadGray(const std::filesystem::path& path);
// Writes a PNG (creating its folder); throws ulysse::Error when it cannot.
void WritePng(const cv::Mat& image, const std::filesystem::path& path);

}  // namespace ulysse::cli
