#pragma once
// The tracker's results as JSON, the same in every command that prints them
// (track --report, localize --json, init-pose --json).
#include <nlohmann/json.hpp>

#include "core/geometry/attitude.h"
#include "core/tracking/localizer.h"
#include "core/tracking/relocalizer.h"

namespace ulysse::cli {

nlohmann::json AttitudeJson(const Attitude& attitude);
// [tx, ty, tz, qx, qy, qz, qw] (TUM order) of a world_from_cam.
nlohmann::json TumJson(const Rigid3& world_from_cam);
// The integrity figures of a step (NaN as null) and its last trusted pose.
nlohmann::json IntegrityJson(const StepResult& result);
// status, reason, world_from_cam, time_ms, hypotheses [{world_from_cam, support_px, ...}].
nlohmann::json RelocalizeJson(const RelocalizeResult& result);

}  // namespace ulysse::cli
