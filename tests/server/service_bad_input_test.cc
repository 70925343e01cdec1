// At least 30 bad inputs over loopback, each with its status code and a
// message naming the field; none changes the session.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

struct BadInput {
  std::string name;
  std::function<grpc::Status(Client&)> call;
  grpc::StatusCode code;
  std::string message;  // a substring of the status message
};

TEST(BadInput, EachIsRefusedWithItsCodeAndField) {
  const Sequence& seq = AirlockRun();
  TempDir dir;
  ServerProcess server(dir.path() / "data", {"--max-message-bytes", "4000000", "--max-model-bytes", "200000"});
  ASSERT_TRUE(server.Start());
  Client client(server.Options());
  v1::Model model;
  ASSERT_TRUE(client.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok());
  const std::string mid = model.model_id();
  v1::Session session;
  ASSERT_TRUE(client.CreateSession(SessionFor(seq, "robot", mid), &session).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  auto create = [&](std::function<void(v1::CreateSessionRequest*)> edit) {
    return [&seq, mid, edit](Client& c) {
      v1::CreateSessionRequest r = SessionFor(seq, "new-robot", mid);
      edit(&r);
      v1::Session s;
      return c.CreateSession(r, &s);
    };
  };
  auto frame = [&](std::function<void(v1::Frame*)> edit) {
    return [&seq, edit](Client& c) {
      v1::Frame f = FrameOf(seq, "robot", 0, 0);
      edit(&f);
      v1::Localization r;
      return c.LocalizeFrame(f, &r);
    };
  };
  auto upload = [](std::function<void(v1::UploadModelRequest*)> edit) {
    return [edit](Client& c) {
      v1::UploadModelRequest r;
      r.set_name("bad");
      edit(&r);
      v1::Model m;
      return c.UploadModel(r, &m);
    };
  };
  auto add_file = [](v1::UploadModelRequest* r, const std::string& path, const std::string& content) {
    auto* f = r->add_files();
    f->set_path(path);
    f->set_content(content);
  };
  using C = grpc::StatusCode;
  const std::vector<BadInput> cases = {
      // Models.
      {"upload without files", upload([](auto*) {}), C::INVALID_ARGUMENT, "files: at least the main model file"},
      {"upload absolute path", upload([&](auto* r) { add_file(r, "/etc/x.cao", "V1\n"); }), C::INVALID_ARGUMENT,
       "files[0].path: must be a relative path"},
      {"upload dotdot path", upload([&](auto* r) { add_file(r, "../x.cao", "V1\n"); }), C::INVALID_ARGUMENT,
       "files[0].path"},
      {"upload unknown extension", upload([&](auto* r) { add_file(r, "model.stl", "solid"); }), C::INVALID_ARGUMENT,
       "format: unspecified"},
      {"upload cao garbage", upload([&](auto* r) { add_file(r, "m.cao", "V1\nthree\n"); }), C::INVALID_ARGUMENT,
       "files: m.cao:"},
      {"upload cao missing include",
       upload([&](auto* r) { add_file(r, "m.cao", "V1\nload(\"parts/door.cao\")\n0\n0\n0\n0\n0\n0\n"); }),
       C::INVALID_ARGUMENT, "door.cao"},
      {"upload duplicate path",
       upload([&](auto* r) {
         add_file(r, "m.cao", "V1\n");
         add_file(r, "m.cao", "V1\n");
       }),
       C::INVALID_ARGUMENT, "files[1].path: duplicate"},
      {"upload too big", upload([&](auto* r) { add_file(r, "m.obj", std::string(300000, '#')); }),
       C::INVALID_ARGUMENT, "exceed the model limit of 200000"},
      {"upload obj without edges", upload([&](auto* r) { add_file(r, "m.obj", "# nothing\n"); }),
       C::INVALID_ARGUMENT, "files:"},
      {"get unknown model", [](Client& c) { v1::Model m; return c.GetModel("sha256:00", &m); }, C::NOT_FOUND,
       "model_id: no model 'sha256:00'"},
      // Sessions.
      {"create empty id", create([](auto* r) { r->set_session_id(""); }), C::INVALID_ARGUMENT, "session_id: is required"},
      {"create bad id", create([](auto* r) { r->set_session_id("a b/c"); }), C::INVALID_ARGUMENT,
       "session_id: may only hold"},
      {"create long id", create([](auto* r) { r->set_session_id(std::string(65, 'a')); }), C::INVALID_ARGUMENT,
       "session_id: longer than 64"},
      {"create existing", create([](auto* r) { r->set_session_id("robot"); }), C::ALREADY_EXISTS,
       "session 'robot' already exists"},
      {"create unknown model", create([](auto* r) { r->set_model_id("sha256:beef"); }), C::NOT_FOUND,
       "model_id: no model 'sha256:beef'"},
      {"create no camera", create([](auto* r) { r->clear_camera(); }), C::INVALID_ARGUMENT, "camera: is required"},
      {"create fx negative", create([](auto* r) { r->mutable_camera()->set_fx(-1); }), C::INVALID_ARGUMENT, "camera: "},
      {"create fy nan", create([=](auto* r) { r->mutable_camera()->set_fy(nan); }), C::INVALID_ARGUMENT,
       "camera.fy: must be a finite number"},
      {"create zero width", create([](auto* r) { r->mutable_camera()->set_width(0); }), C::INVALID_ARGUMENT, "camera"},
      {"create 3 distortion values",
       create([](auto* r) {
         r->mutable_camera()->clear_distortion();
         for (int i = 0; i < 3; ++i) r->mutable_camera()->add_distortion(0.01);
       }),
       C::INVALID_ARGUMENT, "camera.distortion: needs 0 or 5 values"},
      {"create distortion inf",
       create([=](auto* r) {
         r->mutable_camera()->clear_distortion();
         for (int i = 0; i < 5; ++i) r->mutable_camera()->add_distortion(i == 2 ? inf : 0.0);
       }),
       C::INVALID_ARGUMENT, "camera.distortion[2]: must be a finite number"},
      {"create no initial pose nor mount (planar)",
       create([](auto* r) {
         r->clear_initial_world_from_cam();
         r->mutable_motion()->clear_robot_from_cam();
       }),
       C::INVALID_ARGUMENT, "motion.robot_from_cam: a planar session created without a pose"},
      {"create pose nan", create([=](auto* r) { r->mutable_initial_world_from_cam()->mutable_translation()->set_y(nan); }),
       C::INVALID_ARGUMENT, "initial_world_from_cam.translation.y: must be a finite number"},
      {"create zero quaternion",
       create([](auto* r) {
         auto* q = r->mutable_initial_world_from_cam()->mutable_rotation();
         q->set_x(0), q->set_y(0), q->set_z(0), q->set_w(0);
       }),
       C::INVALID_ARGUMENT, "initial_world_from_cam.rotation: quaternion must not be zero"},
      {"create two correspondences",
       create([](auto* r) {
         auto* c = r->mutable_initial_correspondences();
         for (int i = 0; i < 2; ++i) {
           auto* item = c->add_items();
           item->set_point_i(0), item->set_point_j(1);
           item->mutable_s2()->set_x(10);
         }
       }),
       C::INVALID_ARGUMENT, "initial_correspondences: needs at least 3"},
      {"create correspondence out of range",
       create([](auto* r) {
         auto* c = r->mutable_initial_correspondences();
         for (int i = 0; i < 3; ++i) {
           auto* item = c->add_items();
           item->set_point_i(0), item->set_point_j(100000 + i);
           item->mutable_s2()->set_x(10);
         }
       }),
       C::INVALID_ARGUMENT, "initial_correspondences.items[0]: point index out of range"},
      {"create zero up", create([](auto* r) { r->mutable_motion()->mutable_up()->set_y(0); }), C::INVALID_ARGUMENT,
       "motion.up: must not be the zero vector"},
      {"create bad tracker yaml", create([](auto* r) { r->set_tracker_config_yaml("m4: [unclosed"); }),
       C::INVALID_ARGUMENT, "tracker_config_yaml"},
      {"create unknown tracker key", create([](auto* r) { r->set_tracker_config_yaml("no_such_key: 3\n"); }),
       C::INVALID_ARGUMENT, "no_such_key"},
      {"get unknown session", [](Client& c) { v1::Session s; return c.GetSession("nobody", &s); }, C::NOT_FOUND,
       "session_id: no session 'nobody'"},
      {"delete unknown session", [](Client& c) { return c.DeleteSession("nobody"); }, C::NOT_FOUND, "no session 'nobody'"},
      {"list bad page size", [](Client& c) { v1::ListSessionsResponse r; return c.ListSessions(5000, "", &r); },
       C::INVALID_ARGUMENT, "page_size: must be in 0..1000"},
      {"list bad token", [](Client& c) { v1::ListSessionsResponse r; return c.ListSessions(5, "garbage", &r); },
       C::INVALID_ARGUMENT, "page_token"},
      {"reset without pose",
       [](Client& c) {
         v1::ResetPoseRequest r;
         r.set_session_id("robot");
         v1::Session s;
         return c.ResetPose(r, &s);
       },
       C::INVALID_ARGUMENT, "one of world_from_cam or correspondences"},
      {"overlay before any frame", [](Client& c) { v1::Overlay o; return c.GetOverlay("robot", &o); },
       C::FAILED_PRECONDITION, "has no frame since the server started"},
      // Frames.
      {"frame unknown session", frame([](auto* f) { f->set_session_id("nobody"); }), C::NOT_FOUND,
       "frame.session_id: no session 'nobody'"},
      {"frame negative sequence", frame([](auto* f) { f->set_sequence(-3); }), C::INVALID_ARGUMENT,
       "frame.sequence: must be >= 0"},
      {"frame nan timestamp", frame([=](auto* f) { f->set_timestamp(nan); }), C::INVALID_ARGUMENT, "frame.timestamp"},
      {"frame no image", frame([](auto* f) { f->clear_image(); }), C::INVALID_ARGUMENT, "frame.image: is required"},
      {"frame corrupt png",
       frame([](auto* f) {
         std::string b = f->image().encoded();
         b.resize(b.size() / 3);
         f->mutable_image()->set_encoded(b);
       }),
       C::INVALID_ARGUMENT, "frame.image.encoded: corrupt png"},
      {"frame not an image", frame([](auto* f) { f->mutable_image()->set_encoded("hello world"); }),
       C::INVALID_ARGUMENT, "frame.image.encoded: neither PNG nor JPEG"},
      {"frame wrong size raw",
       frame([](auto* f) {
         auto* raw = f->mutable_image()->mutable_raw();
         raw->set_format(v1::PIXEL_FORMAT_GRAY8);
         raw->set_width(320);
         raw->set_height(240);
         raw->set_data(std::string(320 * 240, '\x80'));
       }),
       C::INVALID_ARGUMENT, "frame.image.raw: image is 320x240 but the session camera is"},
      {"frame raw bytes short",
       frame([&seq](auto* f) {
         auto* raw = f->mutable_image()->mutable_raw();
         raw->set_format(v1::PIXEL_FORMAT_RGB8);
         raw->set_width(seq.camera.width);
         raw->set_height(seq.camera.height);
         raw->set_data(std::string(seq.camera.width * seq.camera.height, '\x80'));
       }),
       C::INVALID_ARGUMENT, "frame.image.raw.data: has"},
      {"frame odometry nan",
       frame([=](auto* f) { f->mutable_odometry()->mutable_absolute()->mutable_rotation()->set_z(nan); }),
       C::INVALID_ARGUMENT, "frame.odometry.absolute.rotation.z: must be a finite number"},
      {"frame relative odometry inf",
       frame([=](auto* f) {
         f->mutable_odometry()->mutable_relative()->mutable_rotation()->set_w(1);
         f->mutable_odometry()->mutable_relative()->mutable_translation()->set_x(-inf);
       }),
       C::INVALID_ARGUMENT, "frame.odometry.relative.translation.x"},
      {"frame over the message limit",
       frame([](auto* f) { f->mutable_image()->set_encoded(std::string(5000000, 'x')); }),
       C::RESOURCE_EXHAUSTED, ""},
  };
  ASSERT_GE(cases.size(), 30u);
  for (const BadInput& c : cases) {
    const grpc::Status s = c.call(client);
    EXPECT_EQ(s.error_code(), c.code) << c.name << ": " << s.error_message();
    EXPECT_NE(s.error_message().find(c.message), std::string::npos) << c.name << ": " << s.error_message();
  }
  // Nothing changed: the session has seen no frame, only one session exists.
  ASSERT_TRUE(client.GetSession("robot", &session).ok());
  EXPECT_EQ(session.last_sequence(), -1);
  EXPECT_EQ(session.stats().frames(), 0);
  v1::ListSessionsResponse list;
  ASSERT_TRUE(client.ListSessions(100, "", &list).ok());
  EXPECT_EQ(list.sessions_size(), 1);
  // And a good frame still works.
  v1::Localization r;
  EXPECT_TRUE(client.LocalizeFrame(FrameOf(seq, "robot", 0, 0), &r).ok());
  EXPECT_EQ(server.Stop(), 0);
}

}  // namespace
}  // namespace ulysse::testing
