#pragma once
// The ONE place where protobuf messages become core types and back. Every
// To* function validates as it converts and, on bad input, returns false with
// *error naming the field ("camera.fx: must be > 0, got -1"); it never throws.
#include <string>
#include <vector>

#include "core/io/sequence.h"
#include "core/tracking/localizer.h"
#include "core/tracking/tracker_config.h"
#include "ulysse/internal/state.pb.h"
#include "ulysse/v1/localizer.pb.h"

namespace ulysse::server {

// [A-Za-z0-9._-]{1,64}
bool ValidateId(const std::string& id, const std::string& field, std::string* error);

bool ToVector3(const v1::Vec3& v, const std::string& field, Vector3* out, std::string* error);
bool ToRigid3(const v1::Pose& pose, const std::string& field, Rigid3* out, std::string* error);
void FromRigid3(const Rigid3& pose, v1::Pose* out);

bool ToCamera(const v1::Camera& camera, const std::string& field, Camera* out, std::string* error);
void FromCamera(const Camera& camera, v1::Camera* out);

// Unset fields take their defaults (planar, +y up, identity camera-in-robot).
bool ToMotion(const v1::Motion& motion, const std::string& field, MotionSpec* out, std::string* error);

// At least 3, finite, distinct points.
bool ToCorrespondences(const v1::Correspondences& c, const std::string& field,
                       std::vector<Correspondence>* out, std::string* error);
void FromCorrespondences(const std::vector<Correspondence>& c, v1::Correspondences* out);

// `has_odometry` false: Odometry::None().
bool ToOdometry(const v1::Frame& frame, Odometry* out, std::string* error);

// The tracker config: defaults overridden by a YAML mapping (may be empty).
bool ToTrackerConfig(const std::string& yaml, const std::string& field, TrackerConfig* out,
                     std::string* error);

v1::TrackStatus FromTrackStatus(TrackStatus status);
TrackStatus ToTrackStatus(v1::TrackStatus status);

// Fills every field of *out that the tracker's result defines (not the
// session id, sequence, timestamps or server-side times).
void FromStepResult(const StepResult& result, v1::Localization* out);
void FromRelocalizeResult(const RelocalizeResult& result, v1::Relocalization* out);
// Absent figures become NaN again.
IntegrityFigures ToIntegrityFigures(const v1::Integrity& integrity);

void FromLocalizerState(const LocalizerState& state, internal::LocalizerState* out);
// Stored state: validated like input (a corrupt store must not crash).
bool ToLocalizerState(const internal::LocalizerState& state, LocalizerState* out, std::string* error);

}  // namespace ulysse::server
