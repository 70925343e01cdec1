#pragma once
// Shared by the CLI's service commands (model, session, overlay, health,
// stream, replay): connection flags, status reporting, and the translation of
// a pose given as text (the sequence translation is sequence_messages.h).
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include <ulysse/client.h>

#include "client/cli/sequence_messages.h"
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

}  // namespace ulysse::cli
