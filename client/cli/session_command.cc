// `ulysse session create|show|list|delete|reset`: the server's sessions.
// `session show --watch` redraws the session every --interval seconds.
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "client/cli/commands.h"
#include "client/cli/service_util.h"
#include "core/base/error.h"
#include "core/io/sequence.h"

namespace ulysse::cli {
namespace {

struct SessionOptions {
  ServiceFlags service;
  std::string id;
  // create
  std::string model;
  std::string sequence;        // camera, motion and initial pose from a manifest
  std::string camera;          // or a camera file
  std::string pose;            // "tx,ty,tz,qx,qy,qz,qw"
  std::string correspondences; // init.yaml
  std::string robot_from_cam;  // the camera mount
  std::string init = "auto";   // with --sequence
  std::string motion = "planar";
  std::string tracker_config;  // YAML file of overrides
  // show
  bool watch = false;
  double interval_s = 1.0;
  int count = 0;               // --watch: stop after this many refreshes (0: until interrupted)
  // list
  int page_size = 100;
  bool json = false;
};

void PrintSession(const v1::Session& s, bool json) {
  if (json) {
    std::printf("%s\n", ToJson(s).c_str());
    return;
  }
  const auto& t = s.world_from_cam().translation();
  const auto& st = s.stats();
  std::printf("%s  model %s\n  status %s%s%s  last sequence %lld\n  position %.4f %.4f %.4f\n"
              "  frames %lld (ok %lld, degraded %lld, lost %lld), mean error %.3f px\n"
              "  initial pose by %s, error %.3f px\n",
              s.session_id().c_str(), s.model_id().c_str(), v1::TrackStatus_Name(s.status()).c_str(),
              s.reason().empty() ? "" : ": ", s.reason().c_str(), static_cast<long long>(s.last_sequence()),
              t.x(), t.y(), t.z(), static_cast<long long>(st.frames()), static_cast<long long>(st.ok()),
              static_cast<long long>(st.degraded()), static_cast<long long>(st.lost()), st.mean_error_px(),
              s.initial_method().c_str(), s.initial_error_px());
  std::fflush(stdout);
}

int RunCreate(const SessionOptions& o) {
  if (o.model.empty()) throw Error("--model: is required");
  v1::CreateSessionRequest r;
  if (!o.sequence.empty()) {
    r = SessionRequestFromSequence(LoadSequence(o.sequence), o.id, o.model, ParseInitialPoseSource(o.init, "--init"));
  } else {
    if (o.camera.empty()) throw Error("--camera or --sequence: is required");
    r.set_session_id(o.id);
    r.set_model_id(o.model);
    const Camera c = LoadCamera(o.camera);
    auto* cam = r.mutable_camera();
    cam->set_width(c.width);
    cam->set_height(c.height);
    cam->set_fx(c.fx);
    cam->set_fy(c.fy);
    cam->set_cx(c.cx);
    cam->set_cy(c.cy);
    if (c.HasDistortion()) {
      for (double d : c.distortion) cam->add_distortion(d);
    }
  }
  if (o.motion == "free") {
    r.mutable_motion()->set_model(v1::MOTION_MODEL_FREE);
  } else if (o.motion != "planar") {
    throw Error("--motion: must be planar or free, got '" + o.motion + "'");
  }
  if (!o.robot_from_cam.empty()) *r.mutable_motion()->mutable_robot_from_cam() = PoseFromText(o.robot_from_cam, "--robot-from-cam");
  if (!o.pose.empty()) *r.mutable_initial_world_from_cam() = PoseFromText(o.pose, "--pose");
  if (!o.correspondences.empty()) *r.mutable_initial_correspondences() = CorrespondencesFromFile(o.correspondences);
  if (!o.tracker_config.empty()) r.set_tracker_config_yaml(ReadFileBytes(o.tracker_config));
  Client client(MakeClientOptions(o.service));
  v1::Session s;
  const grpc::Status status = client.CreateSession(r, &s);
  if (!status.ok()) return ReportError("session create", status);
  PrintSession(s, o.json);
  return kExitOk;
}

int RunShow(const SessionOptions& o) {
  Client client(MakeClientOptions(o.service));
  for (int i = 0;; ++i) {
    v1::Session s;
    const grpc::Status status = client.GetSession(o.id, &s);
    if (!status.ok()) return ReportError("session show", status);
    if (o.watch && !o.json) std::printf("\033[2J\033[H");  // clear the terminal
    PrintSession(s, o.json);
    if (!o.watch || (o.count > 0 && i + 1 >= o.count)) return kExitOk;
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int64_t>(o.interval_s * 1000)));
  }
}

int RunList(const SessionOptions& o) {
  Client client(MakeClientOptions(o.service));
  std::string token;
  int n = 0;
  do {
    v1::ListSessionsResponse page;
    const grpc::Status status = client.ListSessions(o.page_size, token, &page);
    if (!status.ok()) return ReportError("session list", status);
    for (const v1::Session& s : page.sessions()) {
      ++n;
      if (o.json) {
        std::printf("%s\n", ToJson(s).c_str());
      } else {
        std::printf("%-24s %-18s last %-8lld frames %-8lld %s\n", s.session_id().c_str(),
                    v1::TrackStatus_Name(s.status()).c_str(), static_cast<long long>(s.last_sequence()),
                    static_cast<long long>(s.stats().frames()), s.model_id().substr(0, 19).c_str());
      }
    }
    token = page.next_page_token();
  } while (!token.empty());
  if (!o.json) std::printf("%d sessions\n", n);
  return kExitOk;
}

int RunDelete(const SessionOptions& o) {
  Client client(MakeClientOptions(o.service));
  const grpc::Status status = client.DeleteSession(o.id);
  if (!status.ok()) return ReportError("session delete", status);
  std::printf("deleted %s\n", o.id.c_str());
  return kExitOk;
}

int RunReset(const SessionOptions& o) {
  v1::ResetPoseRequest r;
  r.set_session_id(o.id);
  if (!o.pose.empty() == !o.correspondences.empty()) throw Error("reset needs exactly one of --pose or --correspondences");
  if (!o.pose.empty()) *r.mutable_world_from_cam() = PoseFromText(o.pose, "--pose");
  if (!o.correspondences.empty()) *r.mutable_correspondences() = CorrespondencesFromFile(o.correspondences);
  Client client(MakeClientOptions(o.service));
  v1::Session s;
  const grpc::Status status = client.ResetPose(r, &s);
  if (!status.ok()) return ReportError("session reset", status);
  PrintSession(s, o.json);
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("session", "robot sessions on the server");
  sub->require_subcommand(1);
  auto o = std::make_shared<SessionOptions>();
  auto add_common = [&](CLI::App* c, bool needs_id) {
    AddServiceFlags(c, &o->service);
    if (needs_id) c->add_option("--id", o->id, "session id")->required();
    c->add_flag("--json", o->json, "JSON output");
  };
  auto* create = sub->add_subcommand("create", "create a session (admin)");
  add_common(create, true);
  create->add_option("--model", o->model, "model id (from `model upload`)")->required();
  create->add_option("--sequence", o->sequence, "take camera, motion and initial pose from this sequence");
  create->add_option("--camera", o->camera, "camera file (OpenCV YAML or ROS camera_info)");
  create->add_option("--pose", o->pose, "initial world_from_cam \"tx,ty,tz,qx,qy,qz,qw\"");
  create->add_option("--correspondences", o->correspondences, "initial correspondences (init.yaml)");
  create->add_option("--motion", o->motion, "planar or free")->capture_default_str();
  create->add_option("--robot-from-cam", o->robot_from_cam,
                     "the camera mount \"tx,ty,tz,qx,qy,qz,qw\" (robot frame on the floor, y up); a planar session "
                     "without --pose or --correspondences needs it to localize itself");
  create->add_option("--init", o->init,
                     "with --sequence: the first pose from pose, correspondences, auto, or global (none)")
      ->capture_default_str();
  create->add_option("--tracker-config", o->tracker_config, "YAML file of tracker config overrides");
  auto* show = sub->add_subcommand("show", "a session's state");
  add_common(show, true);
  show->add_flag("--watch", o->watch, "refresh until interrupted");
  show->add_option("--interval", o->interval_s, "seconds between refreshes")->capture_default_str();
  show->add_option("--count", o->count, "with --watch: stop after this many refreshes");
  auto* list = sub->add_subcommand("list", "every session");
  add_common(list, false);
  list->add_option("--page-size", o->page_size, "sessions per call")->capture_default_str();
  auto* del = sub->add_subcommand("delete", "delete a session and its history (admin)");
  add_common(del, true);
  auto* reset = sub->add_subcommand("reset", "re-initialise a session's pose (admin)");
  add_common(reset, true);
  reset->add_option("--pose", o->pose, "world_from_cam \"tx,ty,tz,qx,qy,qz,qw\"");
  reset->add_option("--correspondences", o->correspondences, "correspondences (init.yaml)");
  return Command{sub, [o, create, show, list, del, reset] {
                   if (create->parsed()) return RunCreate(*o);
                   if (show->parsed()) return RunShow(*o);
                   if (list->parsed()) return RunList(*o);
                   if (del->parsed()) return RunDelete(*o);
                   if (reset->parsed()) return RunReset(*o);
                   return kExitBadInput;
                 }};
});

}  // namespace
}  // namespace ulysse::cli
