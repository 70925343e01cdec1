#include "client/cli/service_util.h"

#include <google/protobuf/util/json_util.h>

#include <cstdio>
#include <cstdlib>

#include "client/cli/cli_util.h"
#include "core/base/error.h"

namespace ulysse::cli {

void AddServiceFlags(CLI::App* sub, ServiceFlags* f) {
  sub->add_option("--server", f->server, "host:port of ulysse-server")->capture_default_str();
  sub->add_option("--token", f->token, "bearer token (default: $ULYSSE_TOKEN)");
  sub->add_option("--tls-ca", f->tls_ca, "CA certificate (PEM) of the server: enables TLS");
  sub->add_option("--tls-cert", f->tls_cert, "client certificate (PEM) for mutual TLS");
  sub->add_option("--tls-key", f->tls_key, "client private key (PEM) for mutual TLS");
  sub->add_option("--timeout-s", f->timeout_s, "deadline of each call")->capture_default_str();
}

ClientOptions MakeClientOptions(const ServiceFlags& f) {
  ClientOptions o;
  o.target = f.server;
  o.token = f.token;
  if (o.token.empty()) {
    if (const char* env = std::getenv("ULYSSE_TOKEN")) o.token = env;
  }
  if (!f.tls_ca.empty()) {
    o.tls = true;
    o.tls_root_ca_pem = ReadFileBytes(f.tls_ca);
  }
  if (!f.tls_cert.empty()) o.tls_client_cert_pem = ReadFileBytes(f.tls_cert);
  if (!f.tls_key.empty()) o.tls_client_key_pem = ReadFileBytes(f.tls_key);
  o.deadline = std::chrono::milliseconds(static_cast<int64_t>(f.timeout_s * 1000));
  return o;
}

const char* StatusCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "OTHER";
  }
}

int ReportError(const std::string& what, const grpc::Status& s) {
  std::fprintf(stderr, "ulysse %s: %s: %s\n", what.c_str(), StatusCodeName(s.error_code()), s.error_message().c_str());
  switch (s.error_code()) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::NOT_FOUND:
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::OUT_OF_RANGE:
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
      return 2;
    default:
      return 1;
  }
}

std::string ToJson(const google::protobuf::Message& message, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = pretty;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = false;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

v1::Pose PoseFromText(const std::string& text, const std::string& flag) {
  return ToPose(ParsePose(text, flag));
}

}  // namespace ulysse::cli
