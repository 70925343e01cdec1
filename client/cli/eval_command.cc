// `ulysse eval EST GT`: the scoring of `ulysse track` for any two TUM files
// (both world-from-camera): per-frame errors on request, and a summary.
#include <cstdio>
#include <memory>

#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "core/io/sequence.h"
#include "core/io/trajectory_eval.h"

namespace ulysse::cli {
namespace {

struct EvalOptions {
  std::string estimate;
  std::string groundtruth;
  double max_t = 0.05;
  double max_r = 1.0;
  double tolerance = 1e-3;
  bool frames = false;
};

int RunEval(const EvalOptions& o) {
  const std::vector<StampedPose> est = ReadTum(o.estimate);
  const std::vector<StampedPose> gt = ReadTum(o.groundtruth);
  const TrajectoryErrors e = CompareTrajectories(est, gt, o.max_t, o.max_r, o.tolerance);
  if (o.frames) {
    std::printf("%12s %10s %9s %s\n", "timestamp", "t_mm", "r_deg", "ok");
    for (const FrameError& f : e.frames) {
      std::printf("%12.6f %10.3f %9.4f %s\n", f.timestamp, f.translation_m * 1000, f.rotation_deg,
                  f.success ? "yes" : "no");
    }
  }
  std::printf("%s\n", e.Summary().c_str());
  std::printf("success (t <= %.3g m, r <= %.3g deg): %d/%d (%.1f%%)\n", o.max_t, o.max_r, e.success,
              e.matched, 100.0 * e.success_rate);
  if (e.matched == 0) {
    std::fprintf(stderr, "ulysse eval: no estimate has a ground-truth pose within %.3g s\n", o.tolerance);
    return kExitFailed;
  }
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("eval", "Score an estimated TUM trajectory against ground truth");
  auto o = std::make_shared<EvalOptions>();
  sub->add_option("EST", o->estimate, "Estimated trajectory (TUM, world-from-camera)")->required();
  sub->add_option("GT", o->groundtruth, "Ground truth (TUM, world-from-camera)")->required();
  sub->add_option("--max-t", o->max_t, "Success threshold on the position error, metres")->check(Positive());
  sub->add_option("--max-r", o->max_r, "Success threshold on the rotation error, degrees")->check(Positive());
  sub->add_option("--tolerance", o->tolerance, "Timestamp tolerance for pairing, seconds");
  sub->add_flag("--frames", o->frames, "Print the error of every frame");
  return Command{sub, [o] { return RunEval(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
