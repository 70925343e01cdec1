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
  const Rigid3 r = ParsePose(text, flag);
  v1::Pose p;
  p.mutable_translation()->set_x(r.translation.x());
  p.mutable_translation()->set_y(r.translation.y());
  p.mutable_translation()->set_z(r.translation.z());
  p.mutable_rotation()->set_x(r.rotation.x());
  p.mutable_rotation()->set_y(r.rotation.y());
  p.mutable_rotation()->set_z(r.rotation.z());
  p.mutable_rotation()->set_w(r.rotation.w());
  return p;
}

namespace {
void ToVec2(const Vector2& v, v1::Vec2* out) {
  out->set_x(v.x());
  out->set_y(v.y());
}
v1::Correspondences FromCorrespondenceList(const std::vector<Correspondence>& list) {
  v1::Correspondences out;
  for (const Correspondence& c : list) {
    auto* item = out.add_items();
    item->set_point_i(c.point_i);
    item->set_point_j(c.point_j);
    ToVec2(c.s1, item->mutable_s1());
    ToVec2(c.s2, item->mutable_s2());
  }
  return out;
}
}  // namespace

v1::Correspondences CorrespondencesFromFile(const std::string& path) {
  return FromCorrespondenceList(ReadCorrespondences(path));
}

Rigid3 ToRigid(const v1::Pose& p) {
  return Rigid3(Eigen::Quaterniond(p.rotation().w(), p.rotation().x(), p.rotation().y(), p.rotation().z()),
                Vector3(p.translation().x(), p.translation().y(), p.translation().z()));
}

v1::CreateSessionRequest SessionRequestFromSequence(const Sequence& seq, const std::string& session_id,
                                                    const std::string& model_id) {
  v1::CreateSessionRequest r;
  r.set_session_id(session_id);
  r.set_model_id(model_id);
  auto* c = r.mutable_camera();
  c->set_width(seq.camera.width);
  c->set_height(seq.camera.height);
  c->set_fx(seq.camera.fx);
  c->set_fy(seq.camera.fy);
  c->set_cx(seq.camera.cx);
  c->set_cy(seq.camera.cy);
  if (seq.camera.HasDistortion()) {
    for (double d : seq.camera.distortion) c->add_distortion(d);
  }
  auto* m = r.mutable_motion();
  m->set_model(seq.motion == MotionModel::kFree ? v1::MOTION_MODEL_FREE : v1::MOTION_MODEL_PLANAR);
  m->mutable_up()->set_x(seq.up.x());
  m->mutable_up()->set_y(seq.up.y());
  m->mutable_up()->set_z(seq.up.z());
  if (seq.initial_world_from_cam) {
    const Rigid3& w = *seq.initial_world_from_cam;
    auto* p = r.mutable_initial_world_from_cam();
    p->mutable_translation()->set_x(w.translation.x());
    p->mutable_translation()->set_y(w.translation.y());
    p->mutable_translation()->set_z(w.translation.z());
    p->mutable_rotation()->set_x(w.rotation.x());
    p->mutable_rotation()->set_y(w.rotation.y());
    p->mutable_rotation()->set_z(w.rotation.z());
    p->mutable_rotation()->set_w(w.rotation.w());
  } else if (!seq.initial_correspondences.empty()) {
    *r.mutable_initial_correspondences() = FromCorrespondenceList(seq.initial_correspondences);
  } else {
    throw Error(seq.directory.string() + ": the sequence has neither an initial pose nor initial correspondences");
  }
  return r;
}

std::vector<std::string> LoadFrameBytes(const Sequence& seq) {
  std::vector<std::string> out;
  out.reserve(seq.frames.size());
  for (const FrameRef& f : seq.frames) out.push_back(ReadFileBytes(f.path.string()));
  return out;
}

namespace {
std::optional<Rigid3> At(const std::vector<StampedPose>& poses, double t) {
  for (const StampedPose& p : poses) {
    if (std::abs(p.timestamp - t) < 1e-3) return p.pose;
  }
  return std::nullopt;
}
}  // namespace

std::optional<Rigid3> OdometryAt(const Sequence& seq, double t) { return At(seq.odometry, t); }
std::optional<Rigid3> GroundTruthAt(const Sequence& seq, double t) { return At(seq.groundtruth, t); }

}  // namespace ulysse::cli
