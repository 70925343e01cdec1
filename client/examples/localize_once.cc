// Example client of the ulysse service: health check, model upload, session
// creation at a known pose, one frame, the result.
//
//   localize_once ADDR MODEL.cao IMAGE.png fx fy cx cy width height "tx ty tz qx qy qz qw" [TOKEN]
//
// Built in the ulysse tree, or stand-alone against an installed ulysse
// (see CMakeLists.txt next to this file: find_package(ulysse) + ulysse::client).
#include <ulysse/client.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace {
void PrintUsage(std::FILE* out, const char* program) {
  std::fprintf(out, "usage: %s ADDR MODEL IMAGE fx fy cx cy width height \"tx ty tz qx qy qz qw\" [TOKEN]\n", program);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    PrintUsage(stdout, argv[0]);
    return 0;
  }
  if (argc < 11) {
    PrintUsage(stderr, argv[0]);
    return 2;
  }
  ulysse::ClientOptions options;
  options.target = argv[1];
  if (argc > 11) options.token = argv[11];
  ulysse::Client client(options);

  bool serving = false;
  if (grpc::Status s = client.Health("", &serving); !s.ok() || !serving) {
    std::fprintf(stderr, "server not serving: %s\n", s.error_message().c_str());
    return 1;
  }
  ulysse::v1::Model model;
  if (grpc::Status s = client.UploadModel(ulysse::ModelRequestFromFile(argv[2]), &model); !s.ok()) {
    std::fprintf(stderr, "UploadModel: %s\n", s.error_message().c_str());
    return 1;
  }
  std::printf("model %s: %d edges, %d faces\n", model.model_id().c_str(), model.edge_count(), model.face_count());

  ulysse::v1::CreateSessionRequest create;
  create.set_session_id("example-robot");
  create.set_model_id(model.model_id());
  auto* cam = create.mutable_camera();
  cam->set_fx(std::atof(argv[4]));
  cam->set_fy(std::atof(argv[5]));
  cam->set_cx(std::atof(argv[6]));
  cam->set_cy(std::atof(argv[7]));
  cam->set_width(std::atoi(argv[8]));
  cam->set_height(std::atoi(argv[9]));
  std::istringstream pose(argv[10]);
  double t[3], q[4];
  pose >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3];
  auto* p = create.mutable_initial_world_from_cam();
  p->mutable_translation()->set_x(t[0]);
  p->mutable_translation()->set_y(t[1]);
  p->mutable_translation()->set_z(t[2]);
  p->mutable_rotation()->set_x(q[0]);
  p->mutable_rotation()->set_y(q[1]);
  p->mutable_rotation()->set_z(q[2]);
  p->mutable_rotation()->set_w(q[3]);
  ulysse::v1::Session session;
  grpc::Status s = client.CreateSession(create, &session);
  if (!s.ok() && s.error_code() != grpc::StatusCode::ALREADY_EXISTS) {
    std::fprintf(stderr, "CreateSession: %s\n", s.error_message().c_str());
    return 1;
  }
  client.GetSession("example-robot", &session);

  ulysse::v1::Frame frame;
  frame.set_session_id("example-robot");
  frame.set_sequence(session.last_sequence() + 1);
  frame.mutable_image()->set_encoded(ulysse::ReadFileBytes(argv[3]));
  ulysse::v1::Localization result;
  if (s = client.LocalizeFrame(frame, &result); !s.ok()) {
    std::fprintf(stderr, "LocalizeFrame: %s\n", s.error_message().c_str());
    return 1;
  }
  const auto& w = result.world_from_cam();
  std::printf("frame %lld: %s, %d matches, %.3f px, position %.3f %.3f %.3f\n",
              static_cast<long long>(result.sequence()), ulysse::v1::TrackStatus_Name(result.status()).c_str(),
              result.matched_size(), result.mean_error_px(), w.translation().x(), w.translation().y(),
              w.translation().z());
  return 0;
}
