#!/usr/bin/env python3
"""Global localization on single frames, scored against ground truth.

    bench/localize_eval.py ULYSSE SEQUENCE_DIR [--frames 1,5,9 | --every K] [--max-t 0.05] [--max-r 1]
                           [--json OUT.json] [--name NAME]

Runs `ULYSSE localize --sequence DIR --frame K --json` on each frame (the
command uses nothing of the frame's ground truth or odometry) and compares
its answer with groundtruth.txt. A frame is
  right      status OK within max-t / max-r,
  wrong-OK   status OK outside them (the defect that must never happen),
  ambiguous  status AMBIGUOUS (candidate_right: the truth is among the hypotheses),
  failed     status FAILED.
Prints one line per frame and a summary line; --json writes both.
"""
import argparse
import json
import math
import os
import subprocess
import sys

from sequence_io import percentile, pose_errors, read_stamps, read_tum


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('ulysse')
    ap.add_argument('sequence')
    ap.add_argument('--frames', default='')
    ap.add_argument('--every', type=int, default=10)
    ap.add_argument('--max-t', type=float, default=0.05)
    ap.add_argument('--max-r', type=float, default=1.0)
    ap.add_argument('--json', default='')
    ap.add_argument('--name', default='')
    ap.add_argument('--quiet', action='store_true')
    a = ap.parse_args()
    stamps = read_stamps(a.sequence)
    gt = read_tum(os.path.join(a.sequence, 'groundtruth.txt'))
    frames = [int(k) for k in a.frames.split(',')] if a.frames else list(range(1, len(stamps) + 1, a.every))
    rows = []
    for k in frames:
        p = subprocess.run([a.ulysse, 'localize', '--sequence', a.sequence, '--frame', str(k), '--json'],
                           capture_output=True, text=True)
        try:
            r = json.loads(p.stdout)
        except json.JSONDecodeError:
            print('localize_eval: frame %d: no JSON (%s)' % (k, p.stderr.strip()[:200]), file=sys.stderr)
            continue
        truth = gt.get(round(stamps[k - 1], 4))
        t, rot = pose_errors(r['world_from_cam'], truth) if truth else (float('nan'), float('nan'))
        within = t <= a.max_t and rot <= a.max_r
        candidate = any(all(e <= m for e, m in zip(pose_errors(h['world_from_cam'], truth), (a.max_t, a.max_r)))
                        for h in r['hypotheses']) if truth else False
        status = r['status']
        verdict = {'OK': 'right' if within else 'wrong-OK', 'AMBIGUOUS': 'ambiguous', 'FAILED': 'failed'}[status]
        rows.append({'frame': k, 'status': status, 'verdict': verdict, 't_err_m': t, 'r_err_deg': rot,
                     'candidate_right': candidate, 'time_ms': r['time_ms'], 'hypotheses': len(r['hypotheses']),
                     'reason': r['reason']})
        if not a.quiet:
            print('  frame %4d %-9s %-9s t %7.3f m r %6.2f deg  truth among hypotheses: %-3s %6.0f ms  %s' % (
                k, status, verdict, t, rot, 'yes' if candidate else 'no', r['time_ms'], r['reason'][:90]))
    n = len(rows)
    count = lambda v: sum(1 for x in rows if x['verdict'] == v)
    times = [x['time_ms'] for x in rows]
    summary = {'name': a.name or os.path.basename(os.path.normpath(a.sequence)), 'frames': n,
               'right': count('right'), 'wrong_ok': count('wrong-OK'), 'ambiguous': count('ambiguous'),
               'ambiguous_with_truth': sum(1 for x in rows if x['verdict'] == 'ambiguous' and x['candidate_right']),
               'failed': count('failed'), 'time_ms_median': percentile(times, 0.5),
               'time_ms_p95': percentile(times, 0.95)}
    print('%-20s frames %3d  right %3d  wrong-OK %d  ambiguous %3d (truth among them %d)  failed %3d  '
          'median %.0f ms  p95 %.0f ms' % (summary['name'], n, summary['right'], summary['wrong_ok'],
                                          summary['ambiguous'], summary['ambiguous_with_truth'], summary['failed'],
                                          summary['time_ms_median'], summary['time_ms_p95']))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump({'summary': summary, 'frames': rows}, f, indent=1)


if __name__ == '__main__':
    main()
