#!/usr/bin/env python3
"""bench/run sections g, h, i, j: integrity, global localization, kidnaps, from nothing.

    bench/integrity_eval.py --ulysse BIN --out DIR [--frames N] [--seeds 201-212]
                            [--jobs 2] [--every K] [--teabox DIR] SECTION...

Sites: the built-in airlock, corridor and warehouse, and one random site per
seed made by bench/eval_sites.py (the tracker's defaults were tuned on the
built-in sites, on seeds below 100 and on 101-112; judge it on seeds from 201 on).

  g  integrity: every site with odometry at 100 %, 75 % and 50 % of the true
     motion (distance and heading alike), and at 75 % with stripes painted
     inside the model faces' borders (--over-reporting: also at 130 % and 150 %);
     N frames each, default config (or
     --config), first pose given. Per run: OK / DEGRADED / LOST, wrong-OK (OK outside
     5 cm / 1 deg), success (not LOST, within 5 cm / 1 deg), the model edges
     the camera sees (mean, from the simulator). And the cost of the checks:
     the built-in airlock run tracked on one core with integrity on and off,
     alternately, twice each, median total per frame.
  h  global localization (`ulysse localize`, nothing of the frame's truth or
     odometry) on every K-th frame of each site's 100 % run, and on
     teabox-blender when --teabox is given: right, wrong-OK, ambiguous (truth
     among the hypotheses), failed, median and p95 time. One core per job.
  j  from nothing: g's runs at 100 %, 75 % and 50 % (the same sequences)
     tracked with `ulysse track --init global` (no first pose, no
     correspondences: the global search on the first frames, then the
     tracker's candidates until one is told apart). Per run: frames until it
     is first right whatever the status (not LOST), until it is first OK and
     right, wrong-OK frames, successful frames after the first OK.
  i  kidnaps: every site, odometry 75 %, carried unseen after frame 25 to
     path position 50 and after frame 55 to position 10 (80 frames). Per
     kidnap: frames until the status is no longer OK (1 = the first frame
     after the carry), until it is OK and right again, and until it is right
     again whatever the status (not LOST); wrong-OK frames; and whether the
     same run without the carries is OK on one of the 10 frames the robot
     lands in (where it never is, the view does not let the image fix the
     pose well enough for OK, kidnap or not).

Every run's sequence, report and log stay in DIR; each section also writes
DIR/<section>.txt (the table) and DIR/<section>.json.
"""
import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import threading

from sequence_io import percentile, pose_errors, read_stamps, read_tum

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BUILT_IN = ['airlock', 'corridor', 'warehouse']
ODOMETRY = [('100%', '1.0'), ('75%', '0.75'), ('50%', '0.5')]
# g's runs: the odometry's scale, and extra simulate options ("paint": stripes
# 3 cm inside every border of the model's faces, lines that are not model edges).
VARIATIONS = [(label, scale, []) for label, scale in ODOMETRY] + [('75%+paint', '0.75', ['--stripes', '0.03'])]
# --over-reporting: an odometry that says more than the robot moved (the other
# end of the error model's 50-150 %).
OVER_REPORTING = [('130%', '1.3', []), ('150%', '1.5', [])]
KIDNAPS = [(25, 50), (55, 10)]


def run(cmd, log):
    with open(log, 'w') as f:
        return subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode


class Bench:
    def __init__(self, a):
        self.a = a
        self.out = os.path.abspath(a.out)
        os.makedirs(self.out, exist_ok=True)
        self.sites = self.make_sites()

    def make_sites(self):
        """[(name, site directory)]: the built-in ones, then the random ones."""
        sites = [(s, os.path.join(ROOT, 'data', 'sites', s)) for s in BUILT_IN]
        if self.a.seeds:
            p = subprocess.run([sys.executable, os.path.join(HERE, 'eval_sites.py'), '--out',
                                os.path.join(self.out, 'sites'), '--seeds', self.a.seeds],
                               capture_output=True, text=True, check=True)
            sites += [(os.path.basename(d), d) for d in p.stdout.split()]
        return sites

    def parallel(self, jobs):
        """Runs the callables two (--jobs) at a time; each gets its job slot."""
        with concurrent.futures.ThreadPoolExecutor(self.a.jobs) as pool:
            slots = list(range(self.a.jobs))
            lock = threading.Lock()

            def wrap(job):
                with lock:
                    slot = slots.pop()
                try:
                    return job(slot)
                finally:
                    with lock:
                        slots.append(slot)
            return list(pool.map(wrap, jobs))

    def pinned(self, slot, cmd):
        """One core per job: taskset -c SLOT."""
        return ['taskset', '-c', str(slot % os.cpu_count())] + cmd

    def simulate(self, site_dir, out, args):
        if os.path.exists(os.path.join(out, 'sequence.yaml')) and self.a.reuse:
            return 0
        return run([self.a.ulysse, 'simulate', '--site', site_dir, '--out', out, '--quiet'] + args, out + '.sim.log')

    def config_args(self):
        return ['--config', self.a.config] if self.a.config else []

    def track(self, seq, report, extra=(), init='pose'):
        return run([self.a.ulysse, 'track', '--sequence', seq, '--quiet', '--init', init, '--report', report]
                   + self.config_args() + list(extra), report[:-5] + '.log')

    # ------------------------------------------------------------------ g
    def section_g(self):
        runs = []
        for i, (name, site_dir) in enumerate(self.sites):
            variations = VARIATIONS + (OVER_REPORTING if self.a.over_reporting else [])
            for j, (label, scale, extra) in enumerate(variations):
                runs.append((name, site_dir, label, scale, extra, 1000 + 10 * i + j))
        d = os.path.join(self.out, 'g')
        os.makedirs(d, exist_ok=True)

        def job(r):
            name, site_dir, label, scale, extra, seed = r

            def go(slot):
                seq = os.path.join(d, '%s_odo%s' % (name, label.replace('%', '')))
                self.simulate(site_dir, seq, ['--frames', str(self.a.frames), '--seed', str(seed),
                                              '--odometry-scale', scale, '--odometry-yaw-scale', scale] + extra)
                self.track(seq, seq + '.json')
                return seq
            return go
        seqs = self.parallel([job(r) for r in runs])
        rows = []
        for (name, site_dir, label, scale, extra, seed), seq in zip(runs, seqs):
            row = {'site': name, 'odometry': label, 'seed': seed}
            try:
                fr = json.load(open(seq + '.json'))['frames']
            except (OSError, ValueError, KeyError) as e:
                row['error'] = str(e)
                rows.append(row)
                continue
            row['frames'] = len(fr)
            row['ok'] = sum(f['status'] == 'OK' for f in fr)
            row['degraded'] = sum(f['status'] == 'DEGRADED' for f in fr)
            row['lost'] = sum(f['status'] == 'LOST' for f in fr)
            row['wrong_ok'] = sum(f['status'] == 'OK' and not f.get('success') for f in fr)
            row['success'] = sum(bool(f.get('success')) for f in fr)
            row['worst_wrong_ok_m'] = max([f['t_err_m'] for f in fr if f['status'] == 'OK' and not f.get('success')]
                                          or [0.0])
            row['integrity_ms_median'] = percentile([f['time_ms'].get('integrity') for f in fr], 0.5)
            row['visible_edges_mean'] = sim_figure(seq, 'visible_edges_mean')
            rows.append(row)
        cost = self.checks_cost(d)
        lines = ['   %-14s %9s %6s %4s %4s %4s %8s %8s %7s %6s' % (
            'site', 'odom', 'frames', 'OK', 'DEG', 'LOST', 'wrong-OK', 'success', 'edges', 'chk_ms')]
        for r in rows:
            if 'error' in r:
                lines.append('   %-14s %9s no report (%s)' % (r['site'], r['odometry'], r['error']))
                continue
            lines.append('   %-14s %9s %6d %4d %4d %4d %8d %7.1f%% %7.1f %6.3f' % (
                r['site'], r['odometry'], r['frames'], r['ok'], r['degraded'], r['lost'], r['wrong_ok'],
                100.0 * r['success'] / max(1, r['frames']), r['visible_edges_mean'], r['integrity_ms_median']))
        good = [r for r in rows if 'error' not in r]
        frames = sum(r['frames'] for r in good)
        below = [r for r in good if r['success'] < 0.97 * r['frames']]
        lines.append('   all: %d runs, %d frames, OK %d, DEGRADED %d, LOST %d, wrong-OK %d (worst %.2f m), '
                     'success %.1f%%; runs below 97%% success: %d (%s)' % (
                         len(good), frames, sum(r['ok'] for r in good), sum(r['degraded'] for r in good),
                         sum(r['lost'] for r in good), sum(r['wrong_ok'] for r in good),
                         max([r['worst_wrong_ok_m'] for r in good] or [0]),
                         100.0 * sum(r['success'] for r in good) / max(1, frames), len(below),
                         ', '.join('%s %s' % (r['site'], r['odometry']) for r in below) or '-'))
        by_kind = {}
        for r in good:
            kind = r['site'].split('-')[0]
            k = by_kind.setdefault(kind, [0, 0, 0])
            k[0] += r['frames']
            k[1] += r['success']
            k[2] += r['wrong_ok']
        lines.append('   by kind: ' + '; '.join('%s %d frames, success %.1f%%, wrong-OK %d' % (
            k, v[0], 100.0 * v[1] / max(1, v[0]), v[2]) for k, v in sorted(by_kind.items())))
        lines.append('   edges: mean model edges in view (simulator); chk_ms: median Localizer integrity stage '
                     '(rival M4 runs are counted in m4)')
        if cost:
            lines.append('   cost of the checks, airlock 100%% run, one core (taskset -c 0), %d frames, median total '
                         'per frame: on %s ms, off %s ms; added %.3f ms (%.3f, %.3f by pair)' % (
                             cost['frames'], '/'.join('%.3f' % v for v in cost['on']),
                             '/'.join('%.3f' % v for v in cost['off']), cost['added_ms'], *cost['added_by_pair']))
        self.write('g', {'runs': rows, 'checks_cost': cost}, lines)

    def checks_cost(self, d):
        seq = os.path.join(d, 'airlock_odo100')
        if not os.path.exists(os.path.join(seq, 'sequence.yaml')):
            return None
        off = os.path.join(d, 'integrity_off.yaml')
        with open(off, 'w') as f:
            # --config's keys too (they must not include integrity's).
            if self.a.config:
                f.write(open(self.a.config).read().rstrip('\n') + '\n')
            f.write('integrity:\n  enabled: false\n')
        on, offs = [], []
        for k in range(2):
            for enabled in (True, False):
                report = os.path.join(d, 'cost_%s_%d.json' % ('on' if enabled else 'off', k))
                extra = self.config_args() if enabled else ['--config', off]
                run(['taskset', '-c', '0', self.a.ulysse, 'track', '--sequence', seq, '--quiet', '--init', 'pose',
                     '--report', report] + extra, report[:-5] + '.log')
                try:
                    s = json.load(open(report))['summary']
                except (OSError, ValueError):
                    return None
                (on if enabled else offs).append(s['time_ms']['total_median'])
        pairs = [a - b for a, b in zip(on, offs)]
        return {'frames': s['frames'], 'on': on, 'off': offs, 'added_by_pair': pairs,
                'added_ms': sum(pairs) / len(pairs)}

    # ------------------------------------------------------------------ h
    def section_h(self):
        d = os.path.join(self.out, 'h')
        os.makedirs(d, exist_ok=True)
        targets = []
        for i, (name, site_dir) in enumerate(self.sites):
            seq = os.path.join(self.out, 'g', '%s_odo100' % name)
            if not os.path.exists(os.path.join(seq, 'sequence.yaml')):
                seq = os.path.join(d, name)
                self.simulate(site_dir, seq, ['--frames', str(self.a.frames), '--seed', str(1000 + 10 * i)])
            targets.append((name, seq, self.a.every))
        if self.a.teabox and os.path.exists(os.path.join(self.a.teabox, 'sequence.yaml')):
            targets.append(('teabox-blender', self.a.teabox, self.a.teabox_every))
        jobs = []
        for name, seq, every in targets:
            n = len(read_stamps(seq))
            for k in range(1, n + 1, every):
                jobs.append((name, seq, k))

        def job(j):
            name, seq, k = j

            def go(slot):
                p = subprocess.run(self.pinned(slot, [self.a.ulysse, 'localize', '--sequence', seq, '--frame', str(k),
                                                      '--json'] + self.config_args()),
                                   capture_output=True, text=True)
                try:
                    return json.loads(p.stdout)
                except ValueError:
                    return {'error': p.stderr.strip()[:300]}
            return go
        answers = self.parallel([job(j) for j in jobs])
        per_site = {}
        truth_cache = {}
        for (name, seq, k), r in zip(jobs, answers):
            if seq not in truth_cache:
                truth_cache[seq] = (read_stamps(seq), read_tum(os.path.join(seq, 'groundtruth.txt')))
            stamps, gt = truth_cache[seq]
            truth = gt.get(round(stamps[k - 1], 4))
            tol = (0.005, 1.0) if name == 'teabox-blender' else (0.05, 1.0)
            s = per_site.setdefault(name, {'site': name, 'frames': 0, 'right': 0, 'wrong_ok': 0, 'ambiguous': 0,
                                           'ambiguous_with_truth': 0, 'failed': 0, 'errors': 0, 'times': [],
                                           'tolerance': tol, 'rows': []})
            s['frames'] += 1
            if 'error' in r or truth is None:
                s['errors'] += 1
                s['rows'].append({'frame': k, 'error': r.get('error', 'no ground truth')})
                continue
            t, rot = pose_errors(r['world_from_cam'], truth)
            within = t <= tol[0] and rot <= tol[1]
            among = any(all(e <= m for e, m in zip(pose_errors(h['world_from_cam'], truth), tol))
                        for h in r['hypotheses'])
            s['times'].append(r['time_ms'])
            if r['status'] == 'OK':
                s['right' if within else 'wrong_ok'] += 1
            elif r['status'] == 'AMBIGUOUS':
                s['ambiguous'] += 1
                s['ambiguous_with_truth'] += among
            else:
                s['failed'] += 1
            s['rows'].append({'frame': k, 'status': r['status'], 't_err_m': t, 'r_err_deg': rot,
                              'truth_among_hypotheses': among, 'time_ms': r['time_ms'], 'reason': r.get('reason', '')})
        lines = ['   %-15s %6s %6s %8s %14s %6s %9s %9s' % ('site', 'frames', 'right', 'wrong-OK',
                                                              'ambig (truth)', 'failed', 'p50 ms', 'p95 ms')]
        total = {'frames': 0, 'right': 0, 'wrong_ok': 0, 'ambiguous': 0, 'ambiguous_with_truth': 0, 'failed': 0,
                 'times': []}
        for s in per_site.values():
            s['time_ms_median'] = percentile(s['times'], 0.5)
            s['time_ms_p95'] = percentile(s['times'], 0.95)
            lines.append('   %-15s %6d %6d %8d %8d (%3d) %6d %9.0f %9.0f%s' % (
                s['site'], s['frames'], s['right'], s['wrong_ok'], s['ambiguous'], s['ambiguous_with_truth'],
                s['failed'] + s['errors'], s['time_ms_median'], s['time_ms_p95'],
                '  (5 mm)' if s['site'] == 'teabox-blender' else ''))
            for key in total:
                total[key] += s[key]
        lines.append('   %-15s %6d %6d %8d %8d (%3d) %6d %9.0f %9.0f' % (
            'all', total['frames'], total['right'], total['wrong_ok'], total['ambiguous'],
            total['ambiguous_with_truth'], total['failed'], percentile(total['times'], 0.5),
            percentile(total['times'], 0.95)))
        lines.append('   right: OK within 5 cm / 1 deg (teabox 5 mm / 1 deg); ambig (truth): AMBIGUOUS, and of '
                     'those the truth among the hypotheses; every %d-th frame, one core per job' % self.a.every)
        for s in per_site.values():
            del s['times']
        self.write('h', {'sites': list(per_site.values())}, lines)

    # ------------------------------------------------------------------ j
    def section_j(self):
        d = os.path.join(self.out, 'j')
        os.makedirs(d, exist_ok=True)
        g = os.path.join(self.out, 'g')
        runs = []
        for i, (name, site_dir) in enumerate(self.sites):
            for j, (label, scale, extra) in enumerate(VARIATIONS):
                if extra:
                    continue
                runs.append((name, site_dir, label, scale, 1000 + 10 * i + j))

        def job(r):
            name, site_dir, label, scale, seed = r

            def go(slot):
                # g's sequence (same seed and options), rendered here if g did not run.
                seq = os.path.join(g, '%s_odo%s' % (name, label.replace('%', '')))
                self.simulate(site_dir, seq, ['--frames', str(self.a.frames), '--seed', str(seed),
                                              '--odometry-scale', scale, '--odometry-yaw-scale', scale])
                report = os.path.join(d, os.path.basename(seq) + '.json')
                self.track(seq, report, init='global')
                return report
            return go
        os.makedirs(g, exist_ok=True)
        reports = self.parallel([job(r) for r in runs])
        rows = []
        for (name, _, label, _, _), report in zip(runs, reports):
            row = {'site': name, 'odometry': label}
            try:
                fr = json.load(open(report))['frames']
            except (OSError, ValueError, KeyError) as e:
                row['error'] = str(e)
                rows.append(row)
                continue
            right_ok = next((i + 1 for i, f in enumerate(fr) if f['status'] == 'OK' and f.get('success')), None)
            row.update({'frames': len(fr),
                        'frames_to_found': next((i + 1 for i, f in enumerate(fr) if f.get('success')), None),
                        'frames_to_right_ok': right_ok,
                        'wrong_ok': sum(f['status'] == 'OK' and not f.get('success') for f in fr),
                        'ok': sum(f['status'] == 'OK' for f in fr),
                        'lost': sum(f['status'] == 'LOST' for f in fr),
                        'success': sum(bool(f.get('success')) for f in fr),
                        'frames_after_ok': 0 if right_ok is None else len(fr) - right_ok + 1,
                        'success_after_ok': 0 if right_ok is None else sum(bool(f.get('success'))
                                                                           for f in fr[right_ok - 1:])})
            rows.append(row)
        fmt = lambda v: '-' if v is None else str(v)
        lines = ['   %-14s %5s %6s %9s %12s %8s %4s %5s %8s %14s' % (
            'site', 'odom', 'frames', 'to right', 'to right OK', 'wrong-OK', 'OK', 'LOST', 'success',
            'success after')]
        for r in rows:
            if 'error' in r:
                lines.append('   %-14s %5s no report (%s)' % (r['site'], r['odometry'], r['error']))
                continue
            lines.append('   %-14s %5s %6d %9s %12s %8d %4d %5d %7.1f%% %14s' % (
                r['site'], r['odometry'], r['frames'], fmt(r['frames_to_found']), fmt(r['frames_to_right_ok']),
                r['wrong_ok'], r['ok'], r['lost'], 100.0 * r['success'] / max(1, r['frames']),
                '-' if not r['frames_after_ok'] else '%d/%d' % (r['success_after_ok'], r['frames_after_ok'])))
        good = [r for r in rows if 'error' not in r]
        within = lambda key, n: sum(1 for r in good if r[key] is not None and r[key] <= n)
        later_never = lambda key: (sum(1 for r in good if r[key] is not None and r[key] > 10),
                                   sum(1 for r in good if r[key] is None))
        after = sum(r['frames_after_ok'] for r in good)
        lines.append('   all: %d runs, %d frames; OK and right within 10 frames: %d, later: %d, never: %d; right '
                     'whatever the status within 10 frames: %d, later: %d, never: %d; wrong-OK frames: %d; '
                     'success %.1f%%, after the first right OK %.1f%% (%d frames)' % (
                         len(good), sum(r['frames'] for r in good), within('frames_to_right_ok', 10),
                         *later_never('frames_to_right_ok'), within('frames_to_found', 10),
                         *later_never('frames_to_found'), sum(r['wrong_ok'] for r in good),
                         100.0 * sum(r['success'] for r in good) / max(1, sum(r['frames'] for r in good)),
                         100.0 * sum(r['success_after_ok'] for r in good) / max(1, after), after))
        lines.append('   ulysse track --init global (no first pose); counts are frames from the first (1 = the '
                     'first frame); "-" = not within the run; success after: successful frames from the first '
                     'right OK frame on')
        self.write('j', {'runs': rows}, lines)

    # ------------------------------------------------------------------ i
    def section_i(self):
        d = os.path.join(self.out, 'i')
        os.makedirs(d, exist_ok=True)
        frames = max(self.a.frames, KIDNAPS[-1][0] + 25)
        runs = [(name, site_dir, 2000 + i) for i, (name, site_dir) in enumerate(self.sites)]

        def job(r):
            name, site_dir, seed = r

            def go(slot):
                seq = os.path.join(d, name)
                args = ['--frames', str(frames), '--seed', str(seed), '--odometry-scale', '0.75',
                        '--odometry-yaw-scale', '0.75']
                # The same run without the carries: whether the view the robot lands in
                # lets a tracker that knows where it is say OK at all.
                self.simulate(site_dir, seq + '_undisturbed', args)
                self.track(seq + '_undisturbed', seq + '_undisturbed.json')
                for k, m in KIDNAPS:
                    args += ['--kidnap', '%d:%d' % (k, m)]
                self.simulate(site_dir, seq, args)
                self.track(seq, seq + '.json')
                return seq
            return go
        seqs = self.parallel([job(r) for r in runs])
        rows = []
        for (name, _, _), seq in zip(runs, seqs):
            try:
                fr = json.load(open(seq + '.json'))['frames']
            except (OSError, ValueError, KeyError) as e:
                rows.append({'site': name, 'error': str(e)})
                continue
            try:
                undisturbed = {f['index']: f for f in json.load(open(seq + '_undisturbed.json'))['frames']}
            except (OSError, ValueError, KeyError):
                undisturbed = None
            by_index = {f['index']: f for f in fr}
            row = {'site': name, 'frames': len(fr), 'wrong_ok': sum(f['status'] == 'OK' and not f.get('success')
                                                                    for f in fr), 'kidnaps': []}
            for n, (k, m) in enumerate(KIDNAPS):
                end = KIDNAPS[n + 1][0] if n + 1 < len(KIDNAPS) else len(fr)
                after = [by_index[i] for i in range(k + 1, end + 1) if i in by_index]
                not_ok = next((i + 1 for i, f in enumerate(after) if f['status'] != 'OK'), None)
                right = next((i + 1 for i, f in enumerate(after) if f['status'] == 'OK' and f.get('success')), None)
                # Right (within the bound, not LOST) whatever the status: the pose found again
                # where the view never lets the image alone fix it well enough for OK.
                found = next((i + 1 for i, f in enumerate(after) if f.get('success')), None)
                # Frame K + j shows path position M + j - 1: the undisturbed run's frame M + j - 1.
                attainable = None if undisturbed is None else any(
                    undisturbed.get(m + j - 1, {}).get('status') == 'OK' for j in range(1, 11))
                row['kidnaps'].append({'after_frame': k, 'to_position': m, 'frames_to_not_ok': not_ok,
                                       'frames_to_right': right, 'frames_to_found': found,
                                       'ok_attainable': attainable,
                                       'wrong_ok': sum(f['status'] == 'OK' and not f.get('success') for f in after)})
            rows.append(row)
        lines = ['   %-14s %-8s %12s %12s %12s %8s %11s' % ('site', 'kidnap', 'to not-OK', 'to right OK', 'to right',
                                                              'wrong-OK', 'OK there')]
        yes_no = lambda v: '?' if v is None else ('yes' if v else 'no')
        fmt = lambda v: '-' if v is None else str(v)
        for r in rows:
            if 'error' in r:
                lines.append('   %-14s no report (%s)' % (r['site'], r['error']))
                continue
            for k in r['kidnaps']:
                lines.append('   %-14s %-8s %12s %12s %12s %8d %11s' % (
                    r['site'], '%d:%d' % (k['after_frame'], k['to_position']), fmt(k['frames_to_not_ok']),
                    fmt(k['frames_to_right']), fmt(k['frames_to_found']), k['wrong_ok'], yes_no(k['ok_attainable'])))
        ks = [k for r in rows if 'error' not in r for k in r['kidnaps']]
        within = lambda key, n: sum(1 for k in ks if k[key] is not None and k[key] <= n)

        def within_later_never(key):
            return (within(key, 10), sum(1 for k in ks if k[key] is not None and k[key] > 10),
                    sum(1 for k in ks if k[key] is None))
        lines.append('   all: %d kidnaps; not OK within 1 frame: %d; OK and right again within 10 frames: %d, '
                     'later: %d, never: %d; wrong-OK frames over the runs: %d' % (
                         len(ks), within('frames_to_not_ok', 1), *within_later_never('frames_to_right'),
                         sum(r['wrong_ok'] for r in rows if 'error' not in r)))
        lines.append('   right again whatever the status (within 5 cm / 1 deg, not LOST) within 10 frames: %d, '
                     'later: %d, never: %d' % within_later_never('frames_to_found'))
        there = [k for k in ks if k['ok_attainable']]
        lines.append('   where the same run without the carries is OK on one of the 10 frames the robot lands in '
                     '("OK there"): %d kidnaps; of those OK and right again within 10 frames: %d' % (
                         len(there), sum(1 for k in there if k['frames_to_right'] is not None and
                                         k['frames_to_right'] <= 10)))
        lines.append('   %d frames per run, odometry 75 %%, kidnaps after frame K to path position M (K:M); counts are '
                     'frames after K (1 = the first frame after the carry); "-" = not within the run' % frames)
        self.write('i', {'runs': rows}, lines)

    def write(self, section, data, lines):
        with open(os.path.join(self.out, section + '.json'), 'w') as f:
            json.dump(data, f, indent=1)
        with open(os.path.join(self.out, section + '.txt'), 'w') as f:
            f.write('\n'.join(lines) + '\n')
        print('\n'.join(lines), flush=True)


def sim_figure(seq, key):
    try:
        for line in open(os.path.join(seq, 'simulation.yaml')):
            if line.startswith(key + ':'):
                return float(line.split(':', 1)[1])
    except (OSError, ValueError):
        pass
    return float('nan')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--ulysse', required=True)
    ap.add_argument('--out', required=True)
    ap.add_argument('--frames', type=int, default=80)
    ap.add_argument('--seeds', default='201-212', help="eval_sites.py seeds ('' for the built-in sites only)")
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--every', type=int, default=10, help='h: every K-th frame of each site')
    ap.add_argument('--teabox', default='', help='h: also teabox-blender (free motion)')
    ap.add_argument('--teabox-every', type=int, default=10)
    ap.add_argument('--reuse', action='store_true', help='keep sequences already simulated in --out')
    ap.add_argument('--config', default='', help='tracker config YAML passed to every ulysse track and localize '
                    '(e.g. bands.enabled false, to compare with the default on the same sequences)')
    ap.add_argument('--over-reporting', action='store_true',
                    help='g: also every site with odometry at 130 %% and 150 %% of the true motion')
    ap.add_argument('sections', nargs='+', choices=['g', 'h', 'i', 'j'])
    a = ap.parse_args()
    b = Bench(a)
    for s in a.sections:
        getattr(b, 'section_' + s)()


if __name__ == '__main__':
    main()
