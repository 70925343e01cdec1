#pragma once
// Shared by the CLI's service commands (model, session, overlay, health,
// stream, replay): connection flags, status reporting, and the translation of
// a sequence directory into session and frame messages.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include <ulysse/client.h>

#include "core/io/sequence.h"

namespace ulysse::cli {

struct ServiceFlags {
  std::string server = "127.0.0.1:50051";
  std::string token;        // empty: $ULYSSE_TOKEN
  std::string tls_ca;       // PEM file; set: TLS
  std::string tls_cert;     // client certificate (mutual TLS)
  std::string tls_key;
  double timeout_s = 30;
};

void AddServiceFlags(CLI::App* sub, ServiceFlags* flags);
ClientOptions MakeClientOptions(const ServiceFlags& flags);

const char* StatusCodeName(grpc::StatusCode code);
// "ulysse <what>: NOT_FOUND: message" on stderr; returns the CLI exit code
// (2 for bad input codes, 1 otherwise).
int ReportError(const std::string& what, const grpc::Status& status);
// A protobuf message as JSON (one line, or indented).
std::string ToJson(const google::protobuf::Message& message, bool pretty = false);

// "tx,ty,tz,qx,qy,qz,qw" -> Pose (TUM order).
v1::Pose PoseFromText(const std::string& text, const std::string& flag);
// init.yaml correspondences file -> message.
v1::Correspondences CorrespondencesFromFile(const std::string& path);

// A session for the sequence: its camera, motion, and initial pose (or its
// correspondences when it has no pose).
v1::CreateSessionRequest SessionRequestFromSequence(const Sequence& sequence, const std::string& session_id,
                                                    const std::string& model_id);
// The frames of a sequence as encoded image bytes, loaded once.
std::vector<std::string> LoadFrameBytes(const Sequence& sequence);
// The odometry of the frame at `timestamp` (absolute, within 1 ms), if any.
std::optional<Rigid3> OdometryAt(const Sequence& sequence, double timestamp);
// The ground-truth world_from_cam at `timestamp` (within 1 ms), if any.
std::optional<Rigid3> GroundTruthAt(const Sequence& sequence, double timestamp);
Rigid3 ToRigid(const v1::Pose& pose);

}  // namespace ulysse::cli
