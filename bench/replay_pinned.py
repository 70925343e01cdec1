#!/usr/bin/env python3
"""bench/replay --pinned (issue 12 §3): the server on one core, the load on the other.

ulysse-server pinned to core 0 with one worker thread, `ulysse replay --raw`
(GRAY8 frames, no decoding) pinned to core 1, the airlock run at --rate Hz per
robot, robots at a random phase each (--seed). In the same run, before and
after the sweep, bench_tracker alone on core 0 (BM_Step/prediction-first, one
thread, the same frames): the tracker-alone throughput the server is compared
with. The sweep offers loads at fractions of the tracker-alone throughput,
finds the peak processed throughput and the saturating load (the least load
whose processed throughput is within 3 % of the peak), then measures half and
1.5x that load. For each point: the server's CPU per thread group
(/proc/PID/task/*/stat), per processed frame. Prints the table and the
ratios of the issue's targets.

Usage: bench/replay --pinned [--duration 20] [--rate 10] [--ramp-up 2] [--seed 1]
                             [--fractions "0.5 0.8 1.0 1.2 1.5"] [--robots "N ..."]
                             [--server-arg=ARG ...] [DIR]
Build dir: $ULYSSE_BUILD_DIR (default ./build); DIR default out/bench/replay-pinned.
"""
import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("ULYSSE_BUILD_DIR", os.path.join(ROOT, "build"))
TICKS = os.sysconf("SC_CLK_TCK")


def thread_cpu(pid):
    """CPU seconds by thread name (comm) of a process."""
    groups = {}
    task = "/proc/%d/task" % pid
    for tid in os.listdir(task):
        try:
            with open("%s/%s/comm" % (task, tid)) as f:
                comm = f.read().strip()
            with open("%s/%s/stat" % (task, tid)) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue  # the thread ended meanwhile
        # utime, stime: fields 14 and 15 of stat, 12 and 13 after the comm.
        groups[comm] = groups.get(comm, 0.0) + (int(fields[11]) + int(fields[12])) / TICKS
    return groups


def process_cpu(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def tracker_alone(seq_dir, out, tag):
    """bench_tracker alone on core 0: (ms a frame wall, ms a frame CPU)."""
    path = os.path.join(out, "bench_tracker-%s.json" % tag)
    subprocess.run(["taskset", "-c", "0", os.path.join(BUILD, "bench", "bench_tracker"), "--sequence=" + seq_dir,
                    "--benchmark_filter=^BM_Step/prediction-first$", "--benchmark_min_time=3",
                    "--benchmark_out=" + path, "--benchmark_out_format=json"],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    b = [x for x in json.load(open(path))["benchmarks"] if x["name"].startswith("BM_Step/prediction-first")][0]
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    return b["real_time"] * scale, b["cpu_time"] * scale


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=20)
    ap.add_argument("--rate", type=float, default=10)
    ap.add_argument("--ramp-up", type=float, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fractions", default="0.5 0.8 1.0 1.2 1.5",
                    help="offered loads, as fractions of the tracker-alone throughput")
    ap.add_argument("--robots", default="",
                    help="measure these robot counts only (no sweep, no derived points)")
    ap.add_argument("--server-arg", action="append", default=[],
                    help="one more ulysse-server argument (repeatable), e.g. --server-arg=--no-sync-full")
    ap.add_argument("out", nargs="?", default=os.path.join(ROOT, "out", "bench", "replay-pinned"))
    a = ap.parse_args()
    if os.cpu_count() < 2:
        sys.exit("bench/replay --pinned: needs 2 cores")
    os.makedirs(a.out, exist_ok=True)
    ulysse = os.path.join(BUILD, "client", "ulysse")
    server_bin = os.path.join(BUILD, "server", "ulysse-server")
    head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print("bench/replay --pinned: server on core 0 (1 worker%s), replay on core 1, raw GRAY8, %.0f Hz, %.0f s a "
          "point (ramp-up %.0f s), seed %d; %s, %s, load %s" % (
              "".join(" " + x for x in a.server_arg), a.rate, a.duration, a.ramp_up, a.seed, head or "?",
              time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), " ".join(open("/proc/loadavg").read().split()[:3])))
    sys.stdout.flush()
    seq_dir = os.path.join(a.out, "airlock")
    if not os.path.exists(os.path.join(seq_dir, "sequence.yaml")):
        subprocess.run([ulysse, "simulate", "--site", "airlock", "--sites-dir", os.path.join(ROOT, "data", "sites"),
                        "--out", seq_dir, "--frames", "60", "--seed", "5", "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)

    alone_before = tracker_alone(seq_dir, a.out, "before")
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    data = tempfile.mkdtemp(prefix="ulysse-pinned-data.")
    log = open(os.path.join(a.out, "server.log"), "w")
    server = subprocess.Popen(["taskset", "-c", "0", server_bin, "--listen-address", "127.0.0.1:%d" % port,
                               "--data-dir", data, "--worker-threads", "1", "--log-level", "warn"] + a.server_arg,
                              stdout=log, stderr=log)
    results = {}
    try:
        for _ in range(100):
            if subprocess.run([ulysse, "health", "--server", "127.0.0.1:%d" % port, "--timeout-s", "1"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0:
                break
            time.sleep(0.1)

        def point(robots):
            if robots in results:
                return results[robots]
            print("-- %d robots" % robots, file=sys.stderr)
            before, cpu0 = thread_cpu(server.pid), process_cpu(server.pid)
            t0 = time.time()
            r = subprocess.run(["taskset", "-c", "1", ulysse, "replay", "--server", "127.0.0.1:%d" % port,
                                "--sequence", seq_dir, "--robots", str(robots), "--rate", str(a.rate), "--duration",
                                str(a.duration), "--ramp-up", str(a.ramp_up), "--seed", str(a.seed), "--raw",
                                "--json"], capture_output=True, text=True)
            wall = time.time() - t0
            after, cpu1 = thread_cpu(server.pid), process_cpu(server.pid)
            try:
                rep = json.loads(r.stdout)
            except ValueError:
                print("   no report: %s" % r.stderr[-500:], file=sys.stderr)
                results[robots] = None
                return None
            with open(os.path.join(a.out, "raw-%d.json" % robots), "w") as f:
                json.dump(rep, f, indent=1)
            # Steady state: the whole seconds after the ramp-up.
            steady = [t for t in rep["timeline"] if int(a.ramp_up) + 1 <= t["second"] < int(rep["duration_s"])]
            secs = max(1, len(steady))
            done = sum(t["answered"] - t["errors"] for t in steady) / secs
            refused = sum(t["errors"] for t in steady) / secs
            processed_all = max(1, rep["server_ms"]["frames"])
            threads = {k: after.get(k, 0) - before.get(k, 0) for k in after}
            res = {"robots": robots, "offered_fps": robots * a.rate, "processed_fps": done, "refused_fps": refused,
                   "errors": rep["errors"], "p50": rep["latency_ms"]["p50"], "p99": rep["latency_ms"]["p99"],
                   "server_cpu_ms_per_frame": (cpu1 - cpu0) * 1e3 / processed_all,
                   "server_cpu_pct": 100 * (cpu1 - cpu0) / wall,
                   "track_cpu": rep["server_ms"]["mean_track_cpu"], "worker_cpu": rep["server_ms"]["mean_worker_cpu"],
                   "queue": rep["server_ms"]["mean_queue"], "server_total": rep["server_ms"]["mean_total"],
                   "threads_ms_per_frame": {k: v * 1e3 / processed_all for k, v in threads.items() if v > 0},
                   "skipped": rep.get("skipped_by_client", 0), "starts": rep.get("starts")}
            results[robots] = res
            print("   processed %.1f fps, refused %.1f/s, p50 %.1f ms, server CPU %.2f ms/frame" % (
                done, refused, res["p50"], res["server_cpu_ms_per_frame"]), file=sys.stderr)
            return res

        alone_fps = 1000.0 / alone_before[0]
        if a.robots:
            for n in a.robots.split():
                point(int(n))
        else:
            for f in [float(x) for x in a.fractions.split()]:
                point(max(1, int(round(f * alone_fps / a.rate))))
            # Half and 1.5x the saturating load; once more if one of them
            # moved the peak (a noisy machine), so the ratios refer to it.
            for _ in range(2):
                ok = [r for r in results.values() if r]
                peak = max(r["processed_fps"] for r in ok)
                sat = min(r["robots"] for r in ok if r["processed_fps"] >= 0.97 * peak)
                wanted = [max(1, int(round(sat * 0.5))), int(round(sat * 1.5))]
                if all(n in results for n in wanted):
                    break
                for n in wanted:
                    if n not in results:
                        point(n)
    finally:
        server.terminate()
        server.wait()
        subprocess.run(["rm", "-rf", data])
    alone_after = tracker_alone(seq_dir, a.out, "after")

    ok = sorted((r for r in results.values() if r), key=lambda r: r["robots"])
    peak_r = max(ok, key=lambda r: r["processed_fps"])
    peak = peak_r["processed_fps"]
    sat = min(r["robots"] for r in ok if r["processed_fps"] >= 0.97 * peak)
    half = results.get(max(1, int(round(sat * 0.5))))
    over = results.get(int(round(sat * 1.5)))
    alone_ms = (alone_before[0] + alone_after[0]) / 2
    alone_fps = 1000.0 / alone_ms
    print("tracker alone on core 0 (bench_tracker --sequence, BM_Step/prediction-first, 1 thread): "
          "%.3f ms a frame wall (%.3f CPU) before the sweep, %.3f (%.3f) after: %.0f frames/s (mean of the two)" % (
              alone_before[0], alone_before[1], alone_after[0], alone_after[1], alone_fps))
    print()
    print("%6s %8s %9s %8s %7s %7s %8s %8s %8s %8s %8s  %s" % (
        "robots", "offered", "processed", "refused", "p50", "p99", "queue", "srv cpu%", "srv ms/f", "track ms",
        "own ms/f", "errors"))
    for r in ok:
        errors = ",".join("%s:%d" % kv for kv in sorted(r["errors"].items())) or "none"
        print("%6d %8.0f %9.1f %8.1f %7.1f %7.1f %8.2f %8.0f %8.3f %8.3f %8.3f  %s" % (
            r["robots"], r["offered_fps"], r["processed_fps"], r["refused_fps"], r["p50"], r["p99"], r["queue"],
            r["server_cpu_pct"], r["server_cpu_ms_per_frame"], r["track_cpu"],
            r["server_cpu_ms_per_frame"] - r["track_cpu"], errors[:40]))
    print()
    print("server CPU per processed frame by thread (ms), at the peak (%d robots):" % peak_r["robots"])
    for k, v in sorted(peak_r["threads_ms_per_frame"].items(), key=lambda kv: -kv[1]):
        print("  %-20s %7.3f" % (k, v))
    if over:
        print("server CPU per processed frame by thread (ms), at 1.5x the saturating load (%d robots):" % over["robots"])
        for k, v in sorted(over["threads_ms_per_frame"].items(), key=lambda kv: -kv[1]):
            print("  %-20s %7.3f" % (k, v))
    print()
    print("targets:")
    print("  peak processed %.1f fps (%d robots) / tracker alone %.0f fps = %.2f (target >= 0.85)" % (
        peak, peak_r["robots"], alone_fps, peak / alone_fps))
    print("  saturating load: %d robots (least load within 3%% of the peak)" % sat)
    if over:
        print("  at 1.5x (%d robots): processed %.1f fps / peak = %.2f (target >= 0.95)" % (
            over["robots"], over["processed_fps"], over["processed_fps"] / peak))
    if half:
        print("  at 0.5x (%d robots): refusals %s, p50 latency %.1f ms = %.1fx the tracker's %.2f ms a frame "
              "(target: none, <= 3x)" % (half["robots"], sum(half["errors"].values()) or "none", half["p50"],
                                         half["p50"] / alone_ms, alone_ms))
    json.dump({"alone_before": alone_before, "alone_after": alone_after, "points": ok},
              open(os.path.join(a.out, "pinned.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
