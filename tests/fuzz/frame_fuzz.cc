// libFuzzer: Frame handling. It goes through SessionService::ProcessFrame of a
// real session (a cube model, SQLite in a temporary directory) exactly as a
// gRPC frame would. Every outcome must be a status; never a crash. Two input
// modes, by the first byte: even, the rest is a serialized ulysse.v1.Frame
// (or garbage); odd, a well-formed frame is built from the bytes (sequence
// step, timestamp, odometry numbers - NaN and infinities included - flags,
// and a raw 64x48 image of the cube's face XOR-ed with the input), so that
// decoding and the tracker itself are exercised, not only the parser.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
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

// Reads the input in order; zeros once exhausted.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t Byte() { return at_ < size_ ? data_[at_++] : 0; }
  double Double() {
    uint8_t b[sizeof(double)];
    for (uint8_t& x : b) x = Byte();
    double d;
    std::memcpy(&d, b, sizeof d);
    return d;
  }
  size_t remaining() const { return size_ - at_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t at_ = 0;
};

void SetPose(Reader& r, ulysse::v1::Pose* p) {
  // A flag byte decides, per pose, between fuzzed numbers and a small valid
  // motion, so that both the validation and the motion model are reached.
  if (r.Byte() & 1) {
    p->mutable_translation()->set_x(r.Double()), p->mutable_translation()->set_y(r.Double());
    p->mutable_translation()->set_z(r.Double());
    p->mutable_rotation()->set_x(r.Double()), p->mutable_rotation()->set_y(r.Double());
    p->mutable_rotation()->set_z(r.Double()), p->mutable_rotation()->set_w(r.Double());
  } else {
    p->mutable_translation()->set_x((r.Byte() - 128) / 1280.0);
    p->mutable_rotation()->set_w(1);
  }
}

ulysse::v1::Frame StructuredFrame(Reader& r) {
  static int64_t sequence = 0;
  ulysse::v1::Frame frame;
  frame.set_session_id("fuzz");
  const uint8_t flags = r.Byte();
  sequence += (flags & 3) == 0 ? 0 : (flags & 3);  // 0: a resend of the last frame
  frame.set_sequence((flags & 4) ? sequence - (r.Byte() % 8) : sequence);
  frame.set_timestamp((flags & 8) ? r.Double() : 0.1 * static_cast<double>(sequence));
  frame.set_force_m3(flags & 16);
  frame.set_want_overlay(flags & 32);
  if (flags & 64) SetPose(r, frame.mutable_odometry()->mutable_relative());
  if (flags & 128) SetPose(r, frame.mutable_odometry()->mutable_absolute());
  // The cube's front face (z = 0, 3 m ahead) as the initial pose sees it.
  const int w = 64, h = 48;
  std::string pixels(static_cast<size_t>(w * h), static_cast<char>(20));
  for (int v = 14; v <= 34; ++v) {
    for (int u = 22; u <= 42; ++u) pixels[static_cast<size_t>(v * w + u)] = static_cast<char>(200);
  }
  for (size_t i = 0; i < pixels.size() && r.remaining() > 0; ++i) pixels[i] = static_cast<char>(pixels[i] ^ r.Byte());
  auto* raw = frame.mutable_image()->mutable_raw();
  raw->set_format(ulysse::v1::PIXEL_FORMAT_GRAY8);
  raw->set_width(w);
  raw->set_height(h);
  raw->set_data(pixels);
  return frame;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Service* s = new Service();
  if (size < 1) return 0;
  ulysse::v1::Frame frame;
  if (data[0] & 1) {
    Reader reader(data + 1, size - 1);
    frame = StructuredFrame(reader);
  } else {
    if (!frame.ParseFromArray(data + 1, static_cast<int>(size - 1))) return 0;
    if (frame.session_id().empty()) frame.set_session_id("fuzz");
  }
  ulysse::v1::Localization result;
  const grpc::Status status = s->service->ProcessFrameSync(frame, &result);
  if (status.ok() && result.sequence() != frame.sequence()) __builtin_trap();
  if (!status.ok() && status.error_message().empty()) __builtin_trap();
  return 0;
}
