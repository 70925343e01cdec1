#!/usr/bin/env python3
"""Random sites of the built-in kinds, for judging the tracker on sites it was
never tuned on (bench/run g, h, i).

    bench/eval_sites.py --out DIR [--seeds 201-212] [--kinds corridor,hall,airlock,warehouse]

Each seed makes one site directory DIR/<kind>-<seed>/ (site.yaml, model.cao,
scene.cao, parts/) that `ulysse simulate --site DIR/<kind>-<seed>` renders. The
kind is kinds[seed % len(kinds)]; everything else (dimensions, spacing of the
repeated structure, what the model lacks, camera, mount, lighting, clutter,
path) is drawn from the seed. The geometry comes from data/sites/make_sites.py.
The defaults of the tracker were tuned on the built-in sites and on seeds
below 100 and 101-112 (the last fix of issue 10 was found on those);
bench/run judges it on seeds from 201 on.
"""
import argparse
import math
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', 'data', 'sites'))
import make_sites  # noqa: E402

KINDS = ['corridor', 'hall', 'airlock', 'warehouse']


def fmt(v):
    return '%.4g' % v


def camera(rng):
    fx = rng.uniform(450, 650)
    return {
        'fx': fx, 'cx': 320 + rng.uniform(-6, 6), 'cy': 240 + rng.uniform(-6, 6),
        'k1': rng.uniform(-0.12, 0.0), 'k2': rng.uniform(0.0, 0.03),
        'height': rng.uniform(0.8, 1.6), 'tilt': rng.uniform(-2, 8),
    }


def weave(rng, points, amp_x, amp_deg):
    """Waypoints through `points` [(x, z, heading)] with random lateral and
    heading offsets."""
    out = []
    for x, z, h in points:
        out.append((x + rng.uniform(-amp_x, amp_x), z, h + rng.uniform(-amp_deg, amp_deg)))
    return out


def along_minus_z(rng, z_start, z_end):
    """Waypoints down an aisle or corridor (x = 0, heading 0) every 2 to 3 m."""
    points = [(0.0, z_start, 0.0)]
    z = z_start
    while z > z_end:
        z -= rng.uniform(2.0, 3.0)
        points.append((0.0, max(z, z_end), 0.0))
    return points


def corridor_site(rng, root):
    W = rng.uniform(1.0, 1.6)
    H = rng.uniform(2.4, 3.2)
    spacing = rng.uniform(2.5, 5.0)
    length = rng.uniform(14, 20)
    z_far = -length + 2
    pillars = []
    z = rng.uniform(-0.5, 0.5)
    while z > z_far + 1.5:
        pillars.append(round(z, 3))
        z -= spacing
    doors = {}
    for side in (-1, 1):
        doors[side] = []
        for a, b in zip(pillars, pillars[1:]):
            if rng.random() < 0.45 and a - b > 1.6:
                doors[side].append(round(0.5 * (a + b) + rng.uniform(-0.2, 0.2), 3))
    make_sites.corridor(root, dict(H=H, W=W, z_far=z_far, z_near=2.0, pillars=pillars, doors=doors))
    path = weave(rng, along_minus_z(rng, 1.5, z_far + 3.0), 0.45 * W, 12)
    clutter = [
        ((-W + 0.02, 0, z_far + 1), (-W + 0.4, 0.8, 0), 2, (0.2, 0.5), True),
        ((W - 0.4, 0, z_far + 1), (W - 0.02, 0.8, 0), 2, (0.2, 0.5), True),
        ((W - 0.012, 1.0, z_far + 2), (W - 0.005, 1.9, 0), 2, (0.2, 0.5), False),
    ]
    return dict(H=H, path=path, clutter=clutter, step=rng.uniform(0.15, 0.3))


def hall_site(rng, root):
    X = rng.uniform(4.0, 7.0)
    Z = rng.uniform(8.0, 12.0)
    H = rng.uniform(3.0, 5.0)
    spacing = rng.uniform(3.0, 4.5)
    side = rng.uniform(0.35, 0.6)
    columns = []
    nx = max(1, int((2 * X - 2) // spacing))
    for i in range(nx):
        x = -X + 1 + (i + 0.5) * (2 * X - 2) / nx
        z = 2.0
        while z < Z - 1.5:
            columns.append((round(x, 3), round(z, 3), side))
            z += spacing
    # The robot's lane runs along z between two column lines; machines stand
    # on the floor around it (never in it) and against the walls.
    xs = sorted(set(x for x, _, _ in columns)) or [0.0]
    lx = 0.5 * (xs[0] + xs[1]) if len(xs) > 1 else xs[0] + spacing / 2
    boxes = []
    for _ in range(rng.randint(4, 8)):
        sx, sy, sz = rng.uniform(0.6, 1.8), rng.uniform(0.8, 2.2), rng.uniform(0.6, 1.6)
        for _try in range(20):
            cx, cz = rng.uniform(-X + sx / 2 + 0.05, X - sx / 2 - 0.05), rng.uniform(sz / 2 + 0.05, Z - 2.5)
            clear_lane = abs(cx - lx) > sx / 2 + 0.9
            clear_cols = all(abs(cx - x) > sx / 2 + side and abs(cz - z) > sz / 2 + side for x, z, _ in columns)
            if clear_lane and clear_cols:
                boxes.append((cx, sy / 2, cz, sx, sy, sz, 0.0, rng.random() < 0.75))
                break
    windows = []
    for s in (-1, 1):
        for k in range(rng.randint(0, 3)):
            windows.append((s, round((k + 1) * Z / 4 + rng.uniform(-0.3, 0.3), 3), rng.uniform(0.8, 1.5),
                            rng.uniform(0.8, 1.1), rng.uniform(1.9, min(2.6, H - 0.3))))
    pipes = [((-X + 0.15, H - 0.4, 0.1), (-X + 0.15, H - 0.4, Z - 0.1), 0.08),
             ((X - 0.2, H - 0.6, 0.1), (X - 0.2, H - 0.6, Z - 0.1), 0.1)]
    signs = [((-X, 1.4, 3.0), (-X + 0.006, 1.9, 3.6)), ((rng.uniform(-2, 2), 1.5, 0.0), (rng.uniform(2.1, 2.8), 2.0, 0.007))]
    make_sites.room(root, dict(X=X, Z=Z, H=H, door=None, columns=columns, boxes=boxes, windows=windows,
                               pipes=pipes, signs=signs))
    z0, z1 = Z - 1.0, max(4.5, 0.45 * Z)
    path = [(lx, z0, 0.0), (lx, 0.66 * z0 + 0.34 * z1, 0.0), (lx, 0.33 * z0 + 0.67 * z1, 0.0), (lx, z1, 0.0)]
    path = weave(rng, path, 0.4, 20)
    clutter = [((-X + 0.1, 0, 0.5), (-X + 1.5, 0.9, Z - 0.5), 3, (0.25, 0.7), True),
               ((X - 1.5, 0, 0.5), (X - 0.1, 0.9, Z - 0.5), 3, (0.25, 0.7), True)]
    return dict(H=H, path=path, clutter=clutter, step=rng.uniform(0.15, 0.3))


def airlock_site(rng, root):
    X = rng.uniform(2.5, 3.5)
    Z = rng.uniform(3.5, 5.0)
    H = rng.uniform(2.6, 3.4)
    half = rng.uniform(0.5, 0.75)
    door = dict(half=half, jamb=rng.uniform(0.2, 0.4), depth=rng.uniform(0.3, 0.6), lintel=rng.uniform(2.1, 2.5),
                open_deg=rng.uniform(40, 90))
    boxes = []
    for s in (-1, 1):
        for _ in range(rng.randint(1, 2)):
            sx, sy, sz = rng.uniform(0.6, 1.1), rng.uniform(0.9, 2.0), rng.uniform(0.4, 0.6)
            cx = s * rng.uniform(half + 0.6 + sx / 2, X - sx / 2 - 0.05)
            boxes.append((cx, sy / 2, sz / 2 + 0.005, sx, sy, sz, 0.0, rng.random() < 0.8))
    pipes = [((-X + 0.12, H - 0.7, 0.05), (-X + 0.12, H - 0.7, Z), 0.08),
             ((X - 0.2, 0.0, 0.15), (X - 0.2, H, 0.15), 0.09)]
    signs = [((-half - 0.9, 1.3, 0.0), (-half - 0.45, 1.85, 0.006))]
    make_sites.room(root, dict(X=X, Z=Z, H=H, door=door, columns=[], boxes=boxes, windows=[], pipes=pipes,
                               signs=signs))
    path = [(-0.9, Z - 0.3, 8), (-0.1, Z - 0.8, -4), (0.8, Z - 1.2, -16), (0.1, Z - 1.6, -3), (-0.7, Z - 1.2, 10)]
    path = weave(rng, path, 0.2, 6)
    clutter = [((-X + 0.1, 0, Z - 1.6), (-X + 1.1, 0.7, Z - 0.1), 2, (0.2, 0.6), True),
               ((X - 1.3, 0, Z - 1.6), (X - 0.1, 0.6, Z - 0.1), 2, (0.2, 0.5), True)]
    return dict(H=H, path=path, clutter=clutter, step=rng.uniform(0.12, 0.2))


def warehouse_site(rng, root):
    p = dict(make_sites.WAREHOUSE)
    p.update(W=rng.uniform(1.2, 1.8), H=rng.uniform(2.8, 4.0), cab_w=rng.uniform(0.6, 1.2),
             cab_h=rng.uniform(1.6, 2.2), cab_d=rng.uniform(0.45, 0.7), per_group=rng.randint(2, 5),
             pillar=rng.uniform(0.3, 0.5), groups=rng.randint(2, 4))
    cabinets, _, z_far = make_sites.warehouse_layout(**p)
    make_sites.warehouse(root, p, lacks_cabinet=(rng.randint(0, 1), rng.randrange(len(cabinets))))
    W = p['W']
    path = weave(rng, along_minus_z(rng, 1.6, z_far + 2.6), 0.3 * W, 10)
    clutter = [((-W + 0.05, 0, z_far + 1), (-W + 0.5, 0.7, 1.0), 2, (0.2, 0.45), True),
               ((W - 0.5, 0, z_far + 1), (W - 0.05, 0.7, 1.0), 2, (0.2, 0.45), True)]
    return dict(H=p['H'], path=path, clutter=clutter, step=rng.uniform(0.15, 0.3))


MAKERS = {'corridor': corridor_site, 'hall': hall_site, 'airlock': airlock_site, 'warehouse': warehouse_site}


def write_site_yaml(path, name, cam, site, rng):
    d = [-rng.uniform(-0.5, 0.5), -1.0, rng.uniform(-0.5, 0.5)]
    with open(path, 'w') as f:
        f.write('# Random evaluation site (bench/eval_sites.py); not a built-in site.\n')
        f.write('name: %s\nmodel: model.cao\nscene: scene.cao\n' % name)
        f.write('camera:\n  width: 640\n  height: 480\n  fx: %s\n  fy: %s\n  cx: %s\n  cy: %s\n'
                '  distortion: [%s, %s, 0.0, 0.0, 0.0]\n' % tuple(
                    fmt(v) for v in (cam['fx'], cam['fx'], cam['cx'], cam['cy'], cam['k1'], cam['k2'])))
        f.write('mount:\n  height: %s\n  tilt_deg: %s\n' % (fmt(min(cam['height'], site['H'] - 0.5)), fmt(cam['tilt'])))
        f.write('path:\n  step: %s\n  frame_period: 0.5\n  waypoints:\n' % fmt(site['step']))
        for x, z, h in site['path']:
            f.write('    - [%s, %s, %s]\n' % (fmt(x), fmt(z), fmt(h)))
        f.write('lighting:\n  direction: [%s, %s, %s]\n  ambient: %s\n  diffuse: %s\n  albedo: [%s, %s]\n'
                '  floor_tile: %s\n' % tuple(fmt(v) for v in (
                    d[0], d[1], d[2], rng.uniform(0.4, 0.55), rng.uniform(0.45, 0.6), rng.uniform(0.25, 0.4),
                    rng.uniform(0.8, 0.9), rng.choice([0.0, 0.5, 0.6]))))
        f.write('clutter:\n')
        for lo, hi, count, size, on_floor in site['clutter']:
            f.write('  - {min: [%s], max: [%s], count: %d, size: [%s, %s], on_floor: %s%s}\n' % (
                ', '.join(fmt(v) for v in lo), ', '.join(fmt(v) for v in hi), count, fmt(size[0]), fmt(size[1]),
                'true' if on_floor else 'false', '' if on_floor else ', max_yaw_deg: 0'))


def parse_seeds(text):
    seeds = []
    for part in text.split(','):
        if '-' in part:
            a, b = part.split('-')
            seeds.extend(range(int(a), int(b) + 1))
        else:
            seeds.append(int(part))
    return seeds


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', required=True)
    ap.add_argument('--seeds', default='201-212')
    ap.add_argument('--kinds', default=','.join(KINDS))
    a = ap.parse_args()
    kinds = a.kinds.split(',')
    for k in kinds:
        if k not in MAKERS:
            sys.exit('eval_sites.py: unknown kind %r (known: %s)' % (k, ', '.join(KINDS)))
    for seed in parse_seeds(a.seeds):
        kind = kinds[seed % len(kinds)]
        rng = random.Random(seed)
        root = os.path.join(a.out, '%s-%d' % (kind, seed))
        os.makedirs(root, exist_ok=True)
        cam = camera(rng)
        site = MAKERS[kind](rng, root)
        write_site_yaml(os.path.join(root, 'site.yaml'), '%s-%d' % (kind, seed), cam, site, rng)
        print(root)


if __name__ == '__main__':
    main()
