// libFuzzer: Frame handling. The input is a serialized ulysse.v1.Frame (or
// garbage); it goes through SessionService::ProcessFrame of a real session
// (a cube model, SQLite in a temporary directory) exactly as a gRPC frame
// would. Every outcome must be a status; never a crash.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "server/session_service.h"
#include "server/sqlite_storage.h"

namespace {

constexpr const char* kCube = R"(V1
8
0 0 0
1 0 0
1 1 0
0 1 0
0 0 1
1 0 1
1 1 1
0 1 1
0
0
6
4 0 3 2 1
4 4 5 6 7
4 0 1 5 4
4 1 2 6 5
4 2 3 7 6
4 3 0 4 7
0
0
)";

struct Service {
  std::filesystem::path dir;
  std::unique_ptr<ulysse::server::SqliteStorage> storage;
  std::unique_ptr<ulysse::server::SessionService> service;
  Service() {
    char pattern[] = "/tmp/ulysse-frame-fuzz-XXXXXX";
    dir = mkdtemp(pattern);
    ulysse::server::SqliteOptions options;
    options.synchronous_full = false;
    storage = std::make_unique<ulysse::server::SqliteStorage>(dir / "db.sqlite", options);
    ulysse::server::ServiceOptions service_options;
    service_options.image.max_width = 256;
    service_options.image.max_height = 256;
    service = std::make_unique<ulysse::server::SessionService>(storage.get(), nullptr, service_options);
    ulysse::v1::UploadModelRequest upload;
    auto* f = upload.add_files();
    f->set_path("cube.cao");
    f->set_content(kCube);
    ulysse::v1::Model model;
    if (!service->UploadModel(upload, &model).ok()) __builtin_trap();
    ulysse::v1::CreateSessionRequest create;
    create.set_session_id("fuzz");
    create.set_model_id(model.model_id());
    auto* cam = create.mutable_camera();
    cam->set_width(64), cam->set_height(48), cam->set_fx(60), cam->set_fy(60), cam->set_cx(32), cam->set_cy(24);
    auto* pose = create.mutable_initial_world_from_cam();
    pose->mutable_rotation()->set_w(1);
    pose->mutable_translation()->set_x(0.5), pose->mutable_translation()->set_y(0.5);
    pose->mutable_translation()->set_z(-3);
    ulysse::v1::Session session;
    if (!service->CreateSession(create, &session).ok()) __builtin_trap();
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Service* s = new Service();
  ulysse::v1::Frame frame;
  if (!frame.ParseFromArray(data, static_cast<int>(size))) return 0;
  if (frame.session_id().empty()) frame.set_session_id("fuzz");
  ulysse::v1::Localization result;
  const grpc::Status status = s->service->ProcessFrameSync(frame, &result);
  if (status.ok() && result.sequence() != frame.sequence()) __builtin_trap();
  if (!status.ok() && status.error_message().empty()) __builtin_trap();
  return 0;
}
