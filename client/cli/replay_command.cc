// `ulysse replay --server ADDR --sequence DIR --robots N --rate HZ --duration S`:
// the load test. N robots, each its own session and stream, replay the
// sequence's frames (forwards then backwards, so that the motion stays
// continuous) at HZ for S seconds. Reports frames sent and answered,
// throughput, latency percentiles, errors by status code and each robot's
// accuracy against the ground truth (sessions must not mix), and the server's
// own stage times (queue, decode, tracker wall and CPU, persistence). Each
// robot starts at a random phase within its period (--seed); the report says
// how the starts spread. Frames a robot's stream skipped because the server
// was over capacity count as RESOURCE_EXHAUSTED answers (skipped_by_client).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <latch>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "client/cli/commands.h"
#include "client/cli/service_util.h"
#include "core/base/error.h"
#include "core/base/statistics.h"

namespace ulysse::cli {
namespace {

struct ReplayOptions {
  ServiceFlags service;
  std::string sequence;
  int robots = 1;
  double rate_hz = 10;
  double duration_s = 10;
  std::string prefix;       // session ids: <prefix>-<i>; default replay-<pid>
  bool keep = false;        // keep the sessions afterwards
  bool json = false;
  int max_in_flight = 4;
  double ramp_up_s = 0;  // robots start spread over max(one period, this)
  uint32_t seed = 1;     // of the robots' phases
  bool raw = false;         // send raw GRAY8 pixels instead of the PNG/JPEG files
};

// Sums of the server's stage times (milliseconds) over answered frames.
struct ServerTimes {
  int64_t frames = 0;
  double queue = 0, decode = 0, track = 0, track_cpu = 0, worker_cpu = 0, persist = 0, total = 0;
  std::vector<double> totals;  // receive to reply, per frame

  void Add(const v1::Localization& r) {
    ++frames;
    queue += r.times().queue_ms();
    decode += r.times().decode_ms();
    track += r.times().track_ms();
    track_cpu += r.times().track_cpu_ms();
    worker_cpu += r.times().worker_cpu_ms();
    persist += r.times().persist_ms();
    const double t = (r.server_reply_unix_s() - r.server_receive_unix_s()) * 1e3;
    total += t;
    totals.push_back(t);
  }
  void Merge(const ServerTimes& o) {
    frames += o.frames;
    queue += o.queue;
    decode += o.decode;
    track += o.track;
    track_cpu += o.track_cpu;
    worker_cpu += o.worker_cpu;
    persist += o.persist;
    total += o.total;
    totals.insert(totals.end(), o.totals.begin(), o.totals.end());
  }
};

// One answer as the robot saw it, for the per-second timeline.
struct Answer {
  double at_s = 0;  // since the start of the run
  double latency_ms = 0;
  bool error = false;
  double server_ms = 0;  // receive to reply on the server (0 for a refusal)
};

struct RobotReport {
  int64_t sent = 0, answered = 0, ok = 0, degraded = 0, lost = 0;
  std::map<std::string, int64_t> errors;
  std::vector<Answer> answers;
  double sum_t_err = 0, sum_r_err = 0, max_t_err = 0;
  int64_t scored = 0;
  int64_t reconnects = 0;
  int64_t skipped = 0;  // by the robot's stream, the server being over capacity
  // Frames refused one after the other: the gap the tracker has to bridge
  // (a robot's results come in order).
  // Frames the robot's stream skipped (the server over capacity) neither end
  // nor extend such a run: it counts the server's refusals, which the server
  // bounds; longest_unprocessed_run counts both.
  int64_t refused_run = 0, longest_refused_run = 0;
  int64_t unprocessed_run = 0, longest_unprocessed_run = 0;
  ServerTimes server;
};

// Frame k of the ping-pong replay: 0 1 .. n-1 n-2 .. 1 0 1 ..
size_t PingPong(int64_t k, size_t n) {
  if (n <= 1) return 0;
  const int64_t period = 2 * static_cast<int64_t>(n) - 2;
  const int64_t r = k % period;
  return static_cast<size_t>(r < static_cast<int64_t>(n) ? r : period - r);
}

int RunReplay(const ReplayOptions& o) {
  if (o.robots < 1) throw Error("--robots: must be >= 1");
  if (!(o.rate_hz > 0)) throw Error("--rate: must be > 0");
  if (!(o.duration_s > 0)) throw Error("--duration: must be > 0");
  if (!(o.ramp_up_s >= 0) || o.ramp_up_s >= o.duration_s) {
    throw Error("--ramp-up: must be >= 0 and shorter than --duration");
  }
  const Sequence seq = LoadSequence(o.sequence);
  if (seq.frames.empty()) throw Error(o.sequence + ": the sequence has no frames");
  const std::vector<v1::Image> frames =
      LoadFrameImages(seq, o.raw ? FrameImageMode::kRawGray8 : FrameImageMode::kEncoded);
  std::vector<std::optional<Rigid3>> truth;
  for (const FrameRef& f : seq.frames) truth.push_back(GroundTruthAt(seq, f.timestamp));
  const std::string prefix = o.prefix.empty() ? "replay-" + std::to_string(getpid()) : o.prefix;

  const ClientOptions client_options = MakeClientOptions(o.service);
  Client admin(client_options);
  v1::Model model;
  grpc::Status s = admin.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model);
  if (!s.ok()) return ReportError("replay: upload model", s);
  for (int i = 0; i < o.robots; ++i) {
    v1::Session session;
    const std::string id = prefix + "-" + std::to_string(i);
    admin.DeleteSession(id);  // a previous run's leftover, if any
    s = admin.CreateSession(SessionRequestFromSequence(seq, id, model.model_id()), &session);
    if (!s.ok()) return ReportError("replay: create session " + id, s);
  }

  // Each robot's start: a random phase within its period (a fleet is not
  // phase-locked: robots started together would all send in the same
  // instant of every period), plus, with --ramp-up, a start spread evenly
  // over the ramp in whole periods (a fleet does not switch on at once, and a
  // session's first frames cost more). Seeded: the same --seed, the same starts.
  const double period_s = 1.0 / o.rate_hz;
  std::vector<double> start_s(o.robots);
  {
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> phase(0.0, period_s);
    const int64_t ramp_periods = static_cast<int64_t>(std::floor(o.ramp_up_s / period_s));
    for (int i = 0; i < o.robots; ++i) {
      const int64_t whole = ramp_periods > 0 ? (ramp_periods * i) / o.robots : 0;
      start_s[i] = whole * period_s + phase(rng);
    }
  }
  // How the starts spread within the period: sorted phases, their gaps, and
  // the most robots whose phases fall in one tenth of the period.
  nlohmann::json spread_json;
  {
    std::vector<double> phases;
    for (double t : start_s) phases.push_back(std::fmod(t, period_s));
    std::sort(phases.begin(), phases.end());
    double min_gap = period_s, max_gap = 0;
    for (size_t i = 0; i < phases.size(); ++i) {
      const double gap = i + 1 < phases.size() ? phases[i + 1] - phases[i] : phases[0] + period_s - phases[i];
      min_gap = std::min(min_gap, gap);
      max_gap = std::max(max_gap, gap);
    }
    int crowded = 0;
    for (size_t i = 0; i < phases.size(); ++i) {
      int n = 0;
      for (size_t j = 0; j < phases.size(); ++j) {
        const double d = std::fmod(phases[j] - phases[i] + period_s, period_s);
        n += d < period_s / 10;
      }
      crowded = std::max(crowded, n);
    }
    spread_json = {{"seed", o.seed},
                   {"period_ms", period_s * 1e3},
                   {"first_start_ms", *std::min_element(start_s.begin(), start_s.end()) * 1e3},
                   {"last_start_ms", *std::max_element(start_s.begin(), start_s.end()) * 1e3},
                   {"phase_min_gap_ms", phases.size() > 1 ? min_gap * 1e3 : period_s * 1e3},
                   {"phase_max_gap_ms", phases.size() > 1 ? max_gap * 1e3 : period_s * 1e3},
                   {"most_in_a_tenth_of_the_period", crowded}};
  }

  std::vector<RobotReport> reports(o.robots);
  std::atomic<int64_t> total_sent{0}, total_answered{0}, total_errors{0};
  std::atomic<bool> stop{false};
  // The clock starts once every robot has its channel and stream: connecting
  // 64 channels takes a while, and robots that start late would make up for
  // it with a burst of frames no real fleet sends.
  std::chrono::steady_clock::time_point t0, end;
  std::latch connected(o.robots), start(1);
  std::vector<std::thread> threads;
  for (int i = 0; i < o.robots; ++i) {
    threads.emplace_back([&, i] {
      RobotReport& rep = reports[i];
      const std::string id = prefix + "-" + std::to_string(i);
      Client client(client_options);  // each robot its own channel
      std::mutex mutex;  // sent_at and rep, shared with the stream's reader thread
      std::map<int64_t, std::chrono::steady_clock::time_point> sent_at;
      RobotStreamOptions stream_options;
      stream_options.max_in_flight = o.max_in_flight;
      stream_options.on_result = [&](v1::Localization r) {
        const auto now = std::chrono::steady_clock::now();
        std::lock_guard lock(mutex);
        auto it = sent_at.find(r.sequence());
        if (it != sent_at.end()) {
          const double latency_ms = std::chrono::duration<double, std::milli>(now - it->second).count();
          rep.answers.push_back({std::chrono::duration<double>(now - t0).count(), latency_ms, r.has_error(),
                                 r.has_error() ? 0.0 : (r.server_reply_unix_s() - r.server_receive_unix_s()) * 1e3});
          sent_at.erase(it);
        }
        ++rep.answered;
        ++total_answered;
        if (r.has_error()) {
          ++rep.errors[StatusCodeName(static_cast<grpc::StatusCode>(r.error().code()))];
          ++total_errors;
          rep.longest_unprocessed_run = std::max(rep.longest_unprocessed_run, ++rep.unprocessed_run);
          if (r.error().message().rfind("skipped by the client", 0) == 0) return;
          rep.longest_refused_run = std::max(rep.longest_refused_run, ++rep.refused_run);
          return;
        }
        rep.refused_run = 0;
        rep.unprocessed_run = 0;
        if (!r.replayed()) rep.server.Add(r);
        if (r.status() == v1::TRACK_STATUS_OK) ++rep.ok;
        if (r.status() == v1::TRACK_STATUS_DEGRADED) ++rep.degraded;
        if (r.status() == v1::TRACK_STATUS_LOST) ++rep.lost;
        const size_t index = PingPong(r.sequence(), frames.size());
        if (truth[index]) {
          const Rigid3 estimate = ToRigid(r.world_from_cam());
          const double te = PositionDistance(estimate, *truth[index]);
          rep.sum_t_err += te;
          rep.max_t_err = std::max(rep.max_t_err, te);
          rep.sum_r_err += RotationDistanceDeg(estimate, *truth[index]);
          ++rep.scored;
        }
      };
      client.WaitForConnected(std::chrono::seconds(10));  // a failure shows as the stream's error
      auto stream = client.OpenRobotStream(stream_options);
      connected.count_down();
      start.wait();
      const auto period = std::chrono::duration<double>(period_s);
      auto next = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(start_s[i]));
      for (int64_t k = 0; std::chrono::steady_clock::now() < end; ++k) {
        std::this_thread::sleep_until(next);
        if (std::chrono::steady_clock::now() >= end) break;
        const size_t index = PingPong(k, frames.size());
        v1::Frame f = FrameFromSequence(seq, index, k, id, frames[index]);
        {
          std::lock_guard lock(mutex);
          sent_at[k] = std::chrono::steady_clock::now();
        }
        if (!stream->Send(std::move(f))) break;
        ++rep.sent;
        ++total_sent;
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      }
      stream->WaitAnswered(std::chrono::seconds(10));
      const grpc::Status status = stream->status();
      rep.reconnects = stream->stats().reconnects;
      rep.skipped = stream->stats().skipped;
      stream->Close();  // every result handed over: rep is ours again
      if (!status.ok()) ++rep.errors[std::string("stream ") + StatusCodeName(status.error_code())];
    });
  }
  connected.wait();
  t0 = std::chrono::steady_clock::now();
  end = t0 + std::chrono::milliseconds(static_cast<int64_t>(o.duration_s * 1000));
  start.count_down();
  // Progress line.
  std::thread progress([&] {
    while (!stop) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "\r[%5.1fs] sent %lld answered %lld errors %lld   ", t,
                   static_cast<long long>(total_sent.load()), static_cast<long long>(total_answered.load()),
                   static_cast<long long>(total_errors.load()));
      std::fflush(stderr);
    }
  });
  for (auto& t : threads) t.join();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stop = true;
  progress.join();
  std::fprintf(stderr, "\n");

  std::vector<double> all;
  ServerTimes server;
  std::map<std::string, int64_t> errors;
  int64_t sent = 0, answered = 0, longest_refused_run = 0, longest_unprocessed_run = 0, skipped = 0;
  nlohmann::json robots = nlohmann::json::array();
  for (int i = 0; i < o.robots; ++i) {
    const RobotReport& r = reports[i];
    for (const Answer& a : r.answers) all.push_back(a.latency_ms);
    server.Merge(r.server);
    for (auto& [k, v] : r.errors) errors[k] += v;
    sent += r.sent;
    answered += r.answered;
    skipped += r.skipped;
    robots.push_back({{"session", prefix + "-" + std::to_string(i)},
                      {"sent", r.sent},
                      {"answered", r.answered},
                      {"ok", r.ok},
                      {"degraded", r.degraded},
                      {"lost", r.lost},
                      {"scored", r.scored},
                      {"mean_translation_error_m", r.scored ? r.sum_t_err / r.scored : 0.0},
                      {"max_translation_error_m", r.max_t_err},
                      {"mean_rotation_error_deg", r.scored ? r.sum_r_err / r.scored : 0.0},
                      {"reconnects", r.reconnects},
                      {"skipped_by_client", r.skipped},
                      {"longest_refused_run", r.longest_refused_run},
                      {"longest_unprocessed_run", r.longest_unprocessed_run}});
    longest_refused_run = std::max(longest_refused_run, r.longest_refused_run);
    longest_unprocessed_run = std::max(longest_unprocessed_run, r.longest_unprocessed_run);
  }
  // Second by second: a load that the server keeps up with is flat; one it
  // sheds shows its errors, not a latency that grows.
  std::map<int, std::vector<const Answer*>> by_second;
  for (const RobotReport& r : reports) {
    for (const Answer& a : r.answers) by_second[static_cast<int>(a.at_s)].push_back(&a);
  }
  nlohmann::json timeline = nlohmann::json::array();
  for (const auto& [second, answers] : by_second) {
    std::vector<double> latencies, server_ms;
    int64_t second_errors = 0;
    for (const Answer* a : answers) {
      latencies.push_back(a->latency_ms);
      second_errors += a->error;
      if (!a->error) server_ms.push_back(a->server_ms);
    }
    timeline.push_back({{"second", second},
                        {"answered", static_cast<int64_t>(answers.size())},
                        {"errors", second_errors},
                        {"p50", Percentile(latencies, 0.5)},
                        {"p99", Percentile(latencies, 0.99)},
                        {"max", *std::max_element(latencies.begin(), latencies.end())},
                        {"server_p99", Percentile(server_ms, 0.99)}});
  }
  const double n = std::max<int64_t>(1, server.frames);
  const nlohmann::json server_json = {{"frames", server.frames},
                                      {"mean_queue", server.queue / n},
                                      {"mean_decode", server.decode / n},
                                      {"mean_track", server.track / n},
                                      {"mean_track_cpu", server.track_cpu / n},
                                      {"mean_worker_cpu", server.worker_cpu / n},
                                      {"mean_persist", server.persist / n},
                                      {"mean_total", server.total / n},
                                      {"p50_total", Percentile(server.totals, 0.5)},
                                      {"p99_total", Percentile(server.totals, 0.99)}};
  nlohmann::json j = {{"robots", o.robots},
                      {"rate_hz", o.rate_hz},
                      {"ramp_up_s", o.ramp_up_s},
                      {"starts", spread_json},
                      {"duration_s", elapsed},
                      {"frames_sent", sent},
                      {"frames_answered", answered},
                      {"throughput_fps", answered / elapsed},
                      {"latency_ms",
                       {{"p50", Percentile(all, 0.50)},
                        {"p95", Percentile(all, 0.95)},
                        {"p99", Percentile(all, 0.99)},
                        {"max", all.empty() ? 0.0 : *std::max_element(all.begin(), all.end())}}},
                      {"errors", errors},
                      {"longest_refused_run", longest_refused_run},
                      {"longest_unprocessed_run", longest_unprocessed_run},
                      {"skipped_by_client", skipped},
                      {"image", o.raw ? "raw GRAY8" : "encoded file bytes"},
                      {"server_ms", server_json},
                      {"timeline", timeline},
                      {"per_robot", robots}};
  if (!o.keep) {
    for (int i = 0; i < o.robots; ++i) admin.DeleteSession(prefix + "-" + std::to_string(i));
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("robots %d at %.1f Hz for %.1f s: sent %lld, answered %lld, %.1f frames/s\n", o.robots, o.rate_hz,
                elapsed, static_cast<long long>(sent), static_cast<long long>(answered), answered / elapsed);
    std::printf("starts (seed %u): random phase within the %.0f ms period, from %.1f to %.1f ms; phase gaps %.1f-%.1f ms, "
                "at most %d robots within a tenth of the period\n",
                o.seed, period_s * 1e3, spread_json["first_start_ms"].get<double>(),
                spread_json["last_start_ms"].get<double>(), spread_json["phase_min_gap_ms"].get<double>(),
                spread_json["phase_max_gap_ms"].get<double>(), spread_json["most_in_a_tenth_of_the_period"].get<int>());
    std::printf("latency ms: p50 %.1f  p95 %.1f  p99 %.1f  max %.1f\n", Percentile(all, 0.5), Percentile(all, 0.95),
                Percentile(all, 0.99), all.empty() ? 0.0 : *std::max_element(all.begin(), all.end()));
    std::printf("server ms per frame (mean): queue %.2f  decode %.2f  track %.2f (CPU %.2f)  worker CPU %.2f  persist %.2f"
                "  receive-to-reply %.2f (p99 %.2f)\n",
                server.queue / n, server.decode / n, server.track / n, server.track_cpu / n, server.worker_cpu / n,
                server.persist / n, server.total / n, Percentile(server.totals, 0.99));
    std::printf("errors:%s\n", errors.empty() ? " none" : "");
    if (skipped > 0) {
      std::printf("  (of the RESOURCE_EXHAUSTED, %lld skipped by the robots' streams, never sent: the server was over "
                  "capacity)\n", static_cast<long long>(skipped));
    }
    for (auto& [k, v] : errors) std::printf("  %s %lld\n", k.c_str(), static_cast<long long>(v));
    if (longest_refused_run > 0) {
      std::printf("longest run of refused frames of one robot: %lld (unprocessed, skipped ones included: %lld)\n",
                  static_cast<long long>(longest_refused_run), static_cast<long long>(longest_unprocessed_run));
    }
    for (const auto& r : robots) {
      std::printf("  %-24s answered %-6lld ok %-6lld lost %-5lld t err mean %.4f m max %.4f m, r err mean %.3f deg\n",
                  r["session"].get<std::string>().c_str(), r["answered"].get<long long>(), r["ok"].get<long long>(),
                  r["lost"].get<long long>(), r["mean_translation_error_m"].get<double>(),
                  r["max_translation_error_m"].get<double>(), r["mean_rotation_error_deg"].get<double>());
    }
  }
  return errors.empty() && answered == sent ? kExitOk : kExitFailed;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("replay", "load test: N robots replay a sequence against the server");
  auto o = std::make_shared<ReplayOptions>();
  AddServiceFlags(sub, &o->service);
  sub->add_option("--sequence", o->sequence, "sequence directory or manifest")->required();
  sub->add_option("--robots", o->robots, "concurrent robots")->capture_default_str();
  sub->add_option("--rate", o->rate_hz, "frames per second per robot")->capture_default_str();
  sub->add_option("--duration", o->duration_s, "seconds")->capture_default_str();
  sub->add_option("--prefix", o->prefix, "session id prefix (default replay-<pid>)");
  sub->add_option("--max-in-flight", o->max_in_flight, "unanswered frames per robot")->capture_default_str();
  sub->add_option("--ramp-up", o->ramp_up_s,
                  "seconds over which the robots start, in whole periods (each also at a random phase within its "
                  "period)")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "seed of the robots' random phases")->capture_default_str();
  sub->add_flag("--keep", o->keep, "keep the sessions afterwards");
  sub->add_flag("--raw", o->raw, "send raw GRAY8 pixels (no decoding on the server) instead of the image files");
  sub->add_flag("--json", o->json, "JSON report");
  return Command{sub, [o] { return RunReplay(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
