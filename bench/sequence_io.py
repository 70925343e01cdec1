"""Reading synthetic and recorded sequences for the bench scripts: frame
stamps, TUM trajectories, pose errors, percentiles."""
import math
import os


def read_stamps(seq):
    """The frame timestamps of sequence directory `seq` (frames.txt)."""
    out = []
    with open(os.path.join(seq, 'frames.txt')) as f:
        for line in f:
            line = line.split('#')[0].split()
            if len(line) >= 2:
                out.append(float(line[0]))
    return out


def read_tum(path):
    """{timestamp rounded to 0.1 ms: [tx, ty, tz, qx, qy, qz, qw]}"""
    poses = {}
    with open(path) as f:
        for line in f:
            line = line.split('#')[0].split()
            if len(line) == 8:
                poses[round(float(line[0]), 4)] = [float(v) for v in line[1:]]
    return poses


def pose_errors(a, b):
    """Position (m) and rotation (deg) distance of two TUM poses."""
    t = math.dist(a[:3], b[:3])
    qa, qb = a[3:], b[3:]
    dot = abs(sum(x * y for x, y in zip(qa, qb))) / (math.hypot(*qa) * math.hypot(*qb))
    return t, math.degrees(2 * math.acos(min(1.0, dot)))


def percentile(values, q):
    """Linear-interpolated percentile (q in [0, 1]) ignoring None and NaN."""
    v = sorted(x for x in values if x is not None and not math.isnan(x))
    if not v:
        return float('nan')
    pos = q * (len(v) - 1)
    i = int(math.floor(pos))
    j = min(len(v) - 1, i + 1)
    return v[i] + (pos - i) * (v[j] - v[i])
