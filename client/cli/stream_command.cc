// `ulysse stream --server ADDR --sequence DIR [--session ID] [--rate HZ]`:
// acts as the robot of a recorded or simulated run. Uploads the model and
// creates the session from the manifest when needed (an existing session
// resumes after its last acknowledged frame), streams the frames through a
// reconnecting RobotStream, prints each result, writes --out (TUM), the
// server's overlays (--overlays DIR), a top-view plot (--plot) and the
// accuracy summary when the sequence has ground truth.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli/service_util.h"
#include "core/base/error.h"
#include "core/io/trajectory_eval.h"
#include "core/viz/trajectory_plot.h"

namespace ulysse::cli {
namespace {

struct StreamOptions {
  ServiceFlags service;
  std::string sequence;
  std::string session;
  std::string init = "auto";  // the session's first pose, when it is created
  double rate_hz = 0;  // 0: as fast as the server answers
  std::string out;
  std::string overlays;  // folder: the server draws each frame's overlay
  std::string plot;
  int max_frames = 0;
  bool json = false;
  bool quiet = false;
};

int RunStream(const StreamOptions& o) {
  const InitialPoseSource init = ParseInitialPoseSource(o.init, "--init");
  const Sequence seq = LoadSequence(o.sequence);
  if (seq.frames.empty()) throw Error(o.sequence + ": the sequence has no frames");
  if (!o.overlays.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.overlays, ec);
    if (ec) throw Error("--overlays: cannot create '" + o.overlays + "': " + ec.message());
  }
  const std::string session_id = o.session.empty() ? seq.directory.filename().string() : o.session;
  Client client(MakeClientOptions(o.service));

  v1::Session session;
  grpc::Status s = client.GetSession(session_id, &session);
  if (s.error_code() == grpc::StatusCode::NOT_FOUND) {
    v1::Model model;
    s = client.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model);
    if (!s.ok()) return ReportError("stream: upload model", s);
    s = client.CreateSession(SessionRequestFromSequence(seq, session_id, model.model_id(), init), &session);
    if (!s.ok()) return ReportError("stream: create session", s);
    std::fprintf(stderr, "session %s created (initial pose by %s, %.3f px)\n", session_id.c_str(),
                 session.initial_method().c_str(), session.initial_error_px());
  } else if (!s.ok()) {
    return ReportError("stream: get session", s);
  } else {
    std::fprintf(stderr, "session %s resumes after frame %lld\n", session_id.c_str(),
                 static_cast<long long>(session.last_sequence()));
  }

  const int64_t first = session.last_sequence() + 1;  // frame index == sequence number
  int64_t last = static_cast<int64_t>(seq.frames.size()) - 1;
  if (o.max_frames > 0) last = std::min<int64_t>(last, first + o.max_frames - 1);
  auto stream = client.OpenRobotStream();
  std::vector<StampedPose> trajectory;
  int errors = 0;
  std::thread sender([&] {
    const auto period = o.rate_hz > 0 ? std::chrono::duration<double>(1.0 / o.rate_hz) : std::chrono::duration<double>(0);
    auto next = std::chrono::steady_clock::now();
    for (int64_t i = first; i <= last; ++i) {
      v1::Image image;
      image.set_encoded(ReadFileBytes(seq.frames[i].path.string()));
      v1::Frame f = FrameFromSequence(seq, static_cast<size_t>(i), i, session_id, image);
      f.set_want_overlay(!o.overlays.empty());
      if (!stream->Send(std::move(f))) return;
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  });
  int64_t received = 0;
  const int64_t expected = std::max<int64_t>(0, last - first + 1);
  while (received < expected) {
    v1::Localization r;
    if (!stream->Next(&r, std::chrono::seconds(60))) break;
    ++received;
    if (r.has_error()) {
      ++errors;
      std::fprintf(stderr, "frame %lld refused: %s: %s\n", static_cast<long long>(r.sequence()),
                   StatusCodeName(static_cast<grpc::StatusCode>(r.error().code())), r.error().message().c_str());
      continue;
    }
    trajectory.push_back({r.timestamp(), ToRigid(r.world_from_cam())});
    if (!o.overlays.empty() && !r.overlay_png().empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "%05lld.png", static_cast<long long>(r.sequence()));
      std::ofstream png(std::filesystem::path(o.overlays) / name, std::ios::binary);
      png << r.overlay_png();
      if (!png) std::fprintf(stderr, "ulysse stream: cannot write %s/%s\n", o.overlays.c_str(), name);
    }
    if (o.json) {
      std::printf("%s\n", ToJson(r).c_str());
    } else if (!o.quiet) {
      const auto& t = r.world_from_cam().translation();
      std::printf("%5lld %-9s %3d matches %6.3f px  pos %8.4f %8.4f %8.4f  %5.1f ms%s%s%s\n",
                  static_cast<long long>(r.sequence()), v1::TrackStatus_Name(r.status()).substr(13).c_str(),
                  r.matched_size(), r.mean_error_px(), t.x(), t.y(), t.z(),
                  (r.server_reply_unix_s() - r.server_receive_unix_s()) * 1e3, r.replayed() ? " (replayed)" : "",
                  r.localizing() ? " (localizing)" : "", r.reason().empty() ? "" : ("  " + r.reason()).c_str());
    }
    std::fflush(stdout);
  }
  const grpc::Status final_status = stream->status();
  stream->Close();
  sender.join();
  if (!o.out.empty()) WriteTum(trajectory, o.out);
  if (!o.plot.empty()) {
    // Odometry drawn in the world frame: aligned on the first estimate.
    std::vector<Vector3> truth, odometry, estimate;
    std::optional<Rigid3> odometry_align;
    for (const StampedPose& p : trajectory) {
      estimate.push_back(p.pose.translation);
      if (auto gt = GroundTruthAt(seq, p.timestamp)) truth.push_back(gt->translation);
      if (auto odom = OdometryAt(seq, p.timestamp)) {
        if (!odometry_align) odometry_align = p.pose * odom->Inverse();
        odometry.push_back((*odometry_align * *odom).translation);
      }
    }
    WritePng(PlotRunTopView(truth, odometry, estimate, seq.up), o.plot);
  }
  const RobotStreamStats st = stream->stats();
  std::fprintf(stderr, "frames %lld sent, %lld answered, %d refused, %lld reconnects, %lld resent\n",
               static_cast<long long>(st.sent), static_cast<long long>(st.answered), errors,
               static_cast<long long>(st.reconnects), static_cast<long long>(st.resent));
  if (!seq.groundtruth.empty() && !trajectory.empty()) {
    const TrajectoryErrors e = CompareTrajectories(trajectory, seq.groundtruth);
    std::fprintf(stderr, "accuracy: %s\n", e.Summary().c_str());
  }
  if (!final_status.ok()) return ReportError("stream", final_status);
  return received == expected && errors == 0 ? kExitOk : kExitFailed;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("stream", "act as the robot of a sequence: stream its frames to the server");
  auto o = std::make_shared<StreamOptions>();
  AddServiceFlags(sub, &o->service);
  sub->add_option("--sequence", o->sequence, "sequence directory or manifest")->required();
  sub->add_option("--session", o->session, "session id (default: the sequence folder's name)");
  sub->add_option("--init", o->init,
                  "a new session's first pose: pose (the manifest's), correspondences (M1 + M2 on the server), "
                  "auto, or global (none: the server localizes the session from its first frames)")
      ->capture_default_str();
  sub->add_option("--rate", o->rate_hz, "frames per second (0: as fast as answered)")->capture_default_str();
  sub->add_option("--out", o->out, "write the trajectory (TUM)");
  sub->add_option("--overlays", o->overlays, "folder: write the server's overlay PNG of every frame");
  sub->add_option("--plot", o->plot, "top-view PNG of ground truth, odometry and estimate");
  sub->add_option("--max-frames", o->max_frames, "stop after this many frames");
  sub->add_flag("--json", o->json, "print each result as JSON");
  sub->add_flag("--quiet", o->quiet, "print only the summary");
  return Command{sub, [o] { return RunStream(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
