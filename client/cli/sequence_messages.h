#pragma once
// A sequence directory (core/io/sequence.h) as service messages: the session
// request of its robot and its frames. Shared by the CLI's `stream` and
// `replay` and by the service's end-to-end tests, so that both speak to the
// server the same way.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/rigid3.h"
#include "core/io/sequence.h"
#include "ulysse/v1/localizer.pb.h"

namespace ulysse::cli {

v1::Pose ToPose(const Rigid3& pose);
Rigid3 ToRigid(const v1::Pose& pose);

// init.yaml correspondences file -> message.
v1::Correspondences CorrespondencesFromFile(const std::string& path);

// Where a session's first pose comes from: the manifest's initial pose, its
// initial correspondences (the server solves M1 + M2, the paper's manual
// first step), the pose when there is one, else the correspondences, or none
// (global: the server localizes the session from its first frames).
enum class InitialPoseSource { kAuto, kPose, kCorrespondences, kGlobal };
// "auto", "pose", "correspondences", "global"; throws ulysse::Error naming `flag` otherwise.
InitialPoseSource ParseInitialPoseSource(const std::string& text, const std::string& flag);

// A session for the sequence: its camera, motion, and first pose from
// `source`. Throws ulysse::Error when the sequence lacks what `source` needs.
v1::CreateSessionRequest SessionRequestFromSequence(const Sequence& sequence, const std::string& session_id,
                                                    const std::string& model_id,
                                                    InitialPoseSource source = InitialPoseSource::kAuto);

// How frames carry their image: the stored file bytes (PNG/JPEG, decoded by
// the server) or raw GRAY8 pixels (decoded here once; no decoding on the
// server, 300 KB a 640x480 frame).
enum class FrameImageMode { kEncoded, kRawGray8 };
// The images of every frame, loaded once. Throws ulysse::Error naming the
// file that cannot be read or decoded.
std::vector<v1::Image> LoadFrameImages(const Sequence& sequence, FrameImageMode mode = FrameImageMode::kEncoded);

// Frame `index` of the sequence as message number `sequence_number`: its
// timestamp, `image`, and its absolute odometry when the sequence has one.
v1::Frame FrameFromSequence(const Sequence& sequence, size_t index, int64_t sequence_number,
                            const std::string& session_id, const v1::Image& image);

// The odometry of the frame at `timestamp` (absolute, within 1 ms), if any.
std::optional<Rigid3> OdometryAt(const Sequence& sequence, double timestamp);
// The ground-truth world_from_cam at `timestamp` (within 1 ms), if any.
std::optional<Rigid3> GroundTruthAt(const Sequence& sequence, double timestamp);

}  // namespace ulysse::cli
