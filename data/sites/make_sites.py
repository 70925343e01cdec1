#!/usr/bin/env python3
"""Writes the .cao files of the built-in sites (airlock, corridor).

The .cao files are committed; this script is how they were made, so that a
change of geometry is one edit here and a re-run:  python3 data/sites/make_sites.py

World frame: metres, +y up, floor at y = 0. Every face is a convex planar
polygon wound counter-clockwise seen from the side it faces (outward normal by
the right-hand rule, the .cao convention LoadCao reads).
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class Part:
    """Points and faces of one .cao file; points are shared by their faces."""

    def __init__(self, title):
        self.title = title
        self.points = []
        self.faces = []

    def point(self, p):
        p = tuple(round(c, 4) + 0.0 for c in p)
        for i, q in enumerate(self.points):
            if q == p:
                return i
        self.points.append(p)
        return len(self.points) - 1

    def face(self, pts, facing):
        """A polygon whose normal is turned towards `facing` (a direction)."""
        n = (0.0, 0.0, 0.0)
        for k in range(len(pts)):  # Newell's normal
            a, b = pts[k], pts[(k + 1) % len(pts)]
            n = (n[0] + (a[1] - b[1]) * (a[2] + b[2]), n[1] + (a[2] - b[2]) * (a[0] + b[0]),
                 n[2] + (a[0] - b[0]) * (a[1] + b[1]))
        if dot(n, facing) < 0:
            pts = list(reversed(pts))
        self.faces.append([self.point(p) for p in pts])

    def box(self, center, size, yaw_deg=0.0, skip=()):
        """A box of `size` (x, y, z) centred at `center`, turned by yaw about +y.
        `skip` names faces left out ('bottom', 'top', 'back'...: -y, +y, -z...)."""
        cx, cy, cz = center
        hx, hy, hz = size[0] / 2, size[1] / 2, size[2] / 2
        c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))

        def P(x, y, z):
            return (cx + c * x + s * z, cy + y, cz - s * x + c * z)

        def D(x, y, z):
            return (c * x + s * z, y, -s * x + c * z)

        corners = {(i, j, k): P(i * hx, j * hy, k * hz) for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)}
        faces = {
            'left': ([(-1, -1, -1), (-1, -1, 1), (-1, 1, 1), (-1, 1, -1)], D(-1, 0, 0)),
            'right': ([(1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1)], D(1, 0, 0)),
            'bottom': ([(-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1)], (0, -1, 0)),
            'top': ([(-1, 1, -1), (-1, 1, 1), (1, 1, 1), (1, 1, -1)], (0, 1, 0)),
            'back': ([(-1, -1, -1), (-1, 1, -1), (1, 1, -1), (1, -1, -1)], D(0, 0, -1)),
            'front': ([(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)], D(0, 0, 1)),
        }
        for name, (keys, facing) in faces.items():
            if name not in skip:
                self.face([corners[k] for k in keys], facing)

    def aabb(self, lo, hi, skip=()):
        center = tuple((a + b) / 2 for a, b in zip(lo, hi))
        size = tuple(b - a for a, b in zip(lo, hi))
        self.box(center, size, 0.0, skip)

    def prism(self, a, b, radius, sides=8):
        """A pipe from a to b (axis-aligned or not) as a prism of `sides` faces."""
        axis = sub(b, a)
        helper = (0, 1, 0) if abs(axis[1]) < 0.9 * math.sqrt(dot(axis, axis)) else (1, 0, 0)
        u = cross(axis, helper)
        lu = math.sqrt(dot(u, u))
        u = tuple(x / lu for x in u)
        v = cross(axis, u)
        lv = math.sqrt(dot(v, v))
        v = tuple(x / lv for x in v)
        ring = []
        for k in range(sides):
            t = 2 * math.pi * (k + 0.5) / sides
            ring.append(tuple(radius * (math.cos(t) * u[i] + math.sin(t) * v[i]) for i in range(3)))
        A = [tuple(a[i] + r[i] for i in range(3)) for r in ring]
        B = [tuple(b[i] + r[i] for i in range(3)) for r in ring]
        for k in range(sides):
            k2 = (k + 1) % sides
            mid = tuple((ring[k][i] + ring[k2][i]) for i in range(3))
            self.face([A[k], A[k2], B[k2], B[k]], mid)
        self.face(A, tuple(-x for x in axis))
        self.face(B, axis)

    def write(self, path, loads=()):
        with open(path, 'w') as f:
            f.write('V1\n# %s\n# Written by data/sites/make_sites.py: edit the script, not this file.\n'
                    % self.title)
            for name in loads:
                f.write('load("%s")\n' % name)
            f.write('# 3D Points\n%d\n' % len(self.points))
            for i, p in enumerate(self.points):
                f.write('%g %g %g  # %d\n' % (p[0], p[1], p[2], i))
            f.write('# 3D Lines\n0\n# Faces from 3D lines\n0\n')
            f.write('# Faces from 3D points\n%d\n' % len(self.faces))
            for face in self.faces:
                f.write('%d %s\n' % (len(face), ' '.join(str(i) for i in face)))
            f.write('# 3D cylinders\n0\n# 3D circles\n0\n')


def includes_only(path, title, loads):
    Part(title).write(path, loads)


# ---------------------------------------------------------------- airlock ---
# The door area of a power-plant airlock: a room x in [-3, 3], z in [0, 4],
# 3 m high; the back wall (z = 0) holds a massive door surround (two jambs
# through the 0.5 m wall and a lintel up to the ceiling) with a thick door
# swung open into the room. Behind the opening: the airlock chamber.
def airlock(root):
    parts = os.path.join(root, 'parts')
    os.makedirs(parts, exist_ok=True)
    H = 3.0

    walls = Part('airlock: back wall panels and side walls (faces turned into the room)')
    walls.face([(-3, 0, 0), (-0.9, 0, 0), (-0.9, H, 0), (-3, H, 0)], (0, 0, 1))
    walls.face([(0.9, 0, 0), (3, 0, 0), (3, H, 0), (0.9, H, 0)], (0, 0, 1))
    walls.face([(-3, 0, 0), (-3, H, 0), (-3, H, 4), (-3, 0, 4)], (1, 0, 0))
    walls.face([(3, 0, 0), (3, 0, 4), (3, H, 4), (3, H, 0)], (-1, 0, 0))
    walls.write(os.path.join(parts, 'walls.cao'))

    surround = Part('airlock: door surround: jambs through the wall, lintel up to the ceiling')
    surround.aabb((-0.9, 0, -0.5), (-0.6, 2.5, 0.2))
    surround.aabb((0.6, 0, -0.5), (0.9, 2.5, 0.2))
    surround.aabb((-1.05, 2.5, -0.5), (1.05, H, 0.3))
    surround.write(os.path.join(parts, 'door_surround.cao'))

    door = Part('airlock: the thick door (1.2 x 2.45 x 0.25 m), open 75 degrees about its hinge')
    # Hinge at the right jamb's front edge; closed, the door would cover x in [-0.6, 0.6].
    open_deg = 75.0
    hinge = (0.6, 0.2)
    a = math.radians(open_deg)
    # Centre of the slab: half its width from the hinge along its swung direction.
    dx, dz = -math.cos(a), math.sin(a)
    nx, nz = math.sin(a), math.cos(a)  # the slab's thickness direction (away from the wall when closed)
    cx = hinge[0] + 0.6 * dx + 0.125 * nx
    cz = hinge[1] + 0.6 * dz + 0.125 * nz
    door.box((cx, 1.235, cz), (1.2, 2.45, 0.25), yaw_deg=open_deg)
    door.write(os.path.join(parts, 'door.cao'))

    cabinets = Part('airlock: two cabinets against the back wall')
    cabinets.aabb((-2.6, 0, 0.005), (-1.6, 1.9, 0.6))
    cabinets.aabb((1.5, 0, 0.005), (2.5, 1.0, 0.5))
    cabinets.write(os.path.join(parts, 'cabinets.cao'))

    # Not in the model: what a CAD model of the plant usually lacks or gets wrong.
    floor = Part('airlock: floor and ceiling of the room and of the chamber (scene only)')
    floor.face([(-3, 0, -3.5), (-3, 0, 4), (3, 0, 4), (3, 0, -3.5)], (0, 1, 0))
    floor.face([(-3, H, -3.5), (3, H, -3.5), (3, H, 4), (-3, H, 4)], (0, -1, 0))
    floor.write(os.path.join(parts, 'floor_ceiling.cao'))

    chamber = Part('airlock: the chamber behind the door (scene only)')
    chamber.face([(-1.6, 0, -3.5), (1.6, 0, -3.5), (1.6, H, -3.5), (-1.6, H, -3.5)], (0, 0, 1))
    chamber.face([(-1.6, 0, -3.5), (-1.6, H, -3.5), (-1.6, H, -0.5), (-1.6, 0, -0.5)], (1, 0, 0))
    chamber.face([(1.6, 0, -3.5), (1.6, 0, -0.5), (1.6, H, -0.5), (1.6, H, -3.5)], (-1, 0, 0))
    chamber.face([(-1.6, 0, -0.5), (-0.9, 0, -0.5), (-0.9, H, -0.5), (-1.6, H, -0.5)], (0, 0, -1))
    chamber.face([(0.9, 0, -0.5), (1.6, 0, -0.5), (1.6, H, -0.5), (0.9, H, -0.5)], (0, 0, -1))
    chamber.aabb((-0.5, 0, -3.5), (0.5, 2.2, -3.42))  # the inner door
    chamber.aabb((-1.5, 0, -3.0), (-1.0, 1.2, -2.0))  # a locker
    chamber.write(os.path.join(parts, 'chamber.cao'))

    pipes = Part('airlock: pipes along the walls (scene only)')
    pipes.prism((-2.88, 2.25, 0.05), (-2.88, 2.25, 4.0), 0.08)
    pipes.prism((-2.9, 2.55, 0.05), (-2.9, 2.55, 4.0), 0.05)
    pipes.prism((-3.0, 2.75, 0.12), (-1.1, 2.75, 0.12), 0.07)
    pipes.prism((2.8, 0.0, 0.15), (2.8, H, 0.15), 0.09)
    pipes.prism((1.1, 2.7, 0.1), (3.0, 2.7, 0.1), 0.06)
    pipes.prism((-2.92, 0.4, 0.05), (-2.92, 0.4, 4.0), 0.04)
    pipes.aabb((2.6, 1.3, 0.05), (2.95, 1.75, 0.3))  # a valve box on the pipe
    pipes.write(os.path.join(parts, 'pipes.cao'))

    extras = Part('airlock: things the model lacks: a locker, crates, signs, the door wheel (scene only)')
    extras.aabb((2.4, 0, 1.4), (2.995, 1.7, 2.2))         # an extra cabinet on the right wall
    extras.aabb((-2.3, 0, 1.6), (-1.7, 0.45, 2.1))        # a crate on the floor
    extras.box((-2.0, 0.6, 1.85), (0.45, 0.3, 0.35), 12)  # a smaller crate on it
    extras.aabb((-1.5, 1.3, 0.0), (-1.05, 1.85, 0.006))   # a warning sign on the back wall
    extras.aabb((1.2, 1.35, 0.0), (1.45, 1.6, 0.008))     # a radiation sign
    extras.aabb((-2.995, 1.0, 2.6), (-2.99, 1.6, 3.4))    # a notice board on the left wall
    extras.aabb((1.2, 1.0, 0.5), (2.3, 1.03, 0.52))       # a shelf lip on the low cabinet
    # The door's hand wheel: a flat box on its room-side face.
    extras.box((cx + 0.15 * nx, 1.25, cz + 0.15 * nz), (0.35, 0.35, 0.05), yaw_deg=open_deg)
    extras.write(os.path.join(parts, 'extras.cao'))

    includes_only(os.path.join(root, 'model.cao'),
                  'airlock: the partial CAD model given to the tracker',
                  ['parts/walls.cao', 'parts/door_surround.cao', 'parts/door.cao', 'parts/cabinets.cao'])
    includes_only(os.path.join(root, 'scene.cao'),
                  'airlock: everything rendered (the model plus what it lacks)',
                  ['model.cao', 'parts/floor_ceiling.cao', 'parts/chamber.cao', 'parts/pipes.cao',
                   'parts/extras.cao'])


# --------------------------------------------------------------- corridor ---
# A straight corridor x in [-1.2, 1.2], 2.6 m high, from z = 2 to z = -16:
# pillars every 4 m on both sides, recessed doors (door leaf and transom up to
# the ceiling) between them, an end wall with a door.
CORRIDOR = dict(H=2.6, W=1.2, z_far=-16.0, z_near=2.0,
                pillars=[0.0, -4.0, -8.0, -12.0],        # pillar centres (both sides), 0.3 m wide
                doors={-1: [-2.0, -10.0], 1: [-6.0, -13.5]})  # door centres per side, 1.0 m wide


def corridor(root, p=CORRIDOR):
    parts = os.path.join(root, 'parts')
    os.makedirs(parts, exist_ok=True)
    H, W = p['H'], p['W']
    z_far, z_near = p['z_far'], p['z_near']
    pillars = p['pillars']
    doors = p['doors']
    wall = Part('corridor: wall sections, pillars, door recesses, end wall')
    pil = wall  # pillars share their wall-side points with the wall sections
    for side in (-1, 1):
        x = side * W
        inward = (-side, 0, 0)
        # Breaks along z: pillar faces and door openings, sorted from far to near.
        breaks = []
        for zc in pillars:
            breaks.append((zc - 0.15, zc + 0.15, 'pillar'))
        for zc in doors[side]:
            breaks.append((zc - 0.5, zc + 0.5, 'door'))
        breaks.sort()
        z = z_far
        for lo, hi, kind in breaks:
            wall.face([(x, 0, z), (x, 0, lo), (x, H, lo), (x, H, z)], inward)
            if kind == 'door':
                d = x + side * 0.12  # recess depth
                wall.face([(x, 0, lo), (d, 0, lo), (d, H, lo), (x, H, lo)], (0, 0, 1))  # reveal
                wall.face([(x, 0, hi), (x, H, hi), (d, H, hi), (d, 0, hi)], (0, 0, -1))
                wall.face([(d, 0, lo), (d, 0, hi), (d, 2.1, hi), (d, 2.1, lo)], inward)  # leaf
                wall.face([(d, 2.1, lo), (d, 2.1, hi), (d, H, hi), (d, H, lo)], inward)  # transom
            z = hi
        wall.face([(x, 0, z), (x, 0, z_near), (x, H, z_near), (x, H, z)], inward)
        for zc in pillars:
            xi = x - side * 0.2
            back = 'left' if side < 0 else 'right'
            pil.aabb((min(x, xi), 0, zc - 0.15), (max(x, xi), H, zc + 0.15), skip=('top', 'bottom', back))
    # End wall with a closed door (a slab 3 cm proud of the wall).
    wall.face([(-W, 0, z_far), (W, 0, z_far), (W, H, z_far), (-W, H, z_far)], (0, 0, 1))
    wall.aabb((-0.45, 0, z_far), (0.45, 2.05, z_far + 0.03), skip=('back', 'bottom'))
    wall.write(os.path.join(parts, 'walls.cao'))

    shell = Part('corridor: floor and ceiling (scene only)')
    shell.face([(-W - 0.2, 0, z_far), (-W - 0.2, 0, z_near), (W + 0.2, 0, z_near), (W + 0.2, 0, z_far)], (0, 1, 0))
    shell.face([(-W - 0.2, H, z_far), (W + 0.2, H, z_far), (W + 0.2, H, z_near), (-W - 0.2, H, z_near)],
               (0, -1, 0))
    shell.write(os.path.join(parts, 'floor_ceiling.cao'))

    fittings = Part('corridor: skirting, ceiling lights, signs, a bin, an extinguisher (scene only)')
    for side in (-1, 1):
        x = side * W
        xi = x - side * 0.015
        # Skirting between the breaks of the wall (not across door openings).
        cuts = sorted([(zc - 0.15, zc + 0.15) for zc in pillars] +
                      [(zc - 0.5, zc + 0.5) for zc in doors[side]])
        z = z_far
        for lo, hi in cuts:
            if lo - z > 0.05:
                fittings.aabb((min(x, xi), 0, z), (max(x, xi), 0.1, lo), skip=('bottom',))
            z = hi
        fittings.aabb((min(x, xi), 0, z), (max(x, xi), 0.1, z_near), skip=('bottom',))
    for zc in [1.0, -1.0, -3.0, -5.0, -7.0, -9.0, -11.0, -13.0, -15.0]:
        fittings.aabb((-0.15, H - 0.06, zc - 0.6), (0.15, H, zc + 0.6), skip=('top',))
    fittings.aabb((-W, 1.4, -3.4), (-W + 0.008, 1.9, -2.9))      # a notice
    fittings.aabb((W - 0.006, 1.5, -8.9), (W, 1.8, -8.4))        # an exit sign
    fittings.aabb((W - 0.4, 0, -2.8), (W - 0.05, 0.6, -2.45))    # a bin
    fittings.prism((-W + 0.12, 0.3, -7.0), (-W + 0.12, 0.85, -7.0), 0.08)  # an extinguisher
    fittings.write(os.path.join(parts, 'fittings.cao'))

    includes_only(os.path.join(root, 'model.cao'), 'corridor: the partial CAD model given to the tracker',
                  ['parts/walls.cao'])
    includes_only(os.path.join(root, 'scene.cao'), 'corridor: everything rendered',
                  ['model.cao', 'parts/floor_ceiling.cao', 'parts/fittings.cao'])


# ------------------------------------------------------------------- room ---
# A generic room for the evaluation sites of bench/eval_sites.py (halls and
# airlock-like rooms this project was not tuned on): walls x in [-X, X],
# z in [0, Z], an optional door surround in the back wall (z = 0) with an open
# door, square columns, machines and cabinets (each in the model or not),
# recessed windows in the side walls; floor, ceiling, pipes and signs are
# scene only. Every key of `p` is documented at ROOM_KEYS.
ROOM_KEYS = """X, Z, H: half width, depth, height (m)
door: None or dict(half=opening half width, jamb=jamb width, depth=wall depth,
      lintel=opening height, open_deg=door swing)
columns: [(x, z, side)]  square columns, floor to ceiling, in the model
boxes: [(cx, cy, cz, sx, sy, sz, yaw_deg, in_model)]  machines and cabinets
windows: [(side -1/1, z_centre, width, sill, top)]  recessed 0.2 m, in the model
pipes: [((x, y, z), (x, y, z), radius)]  scene only
signs: [((x0, y0, z0), (x1, y1, z1))]  thin boxes on walls, scene only"""


def room(root, p):
    parts = os.path.join(root, 'parts')
    os.makedirs(parts, exist_ok=True)
    X, Z, H = p['X'], p['Z'], p['H']
    model = Part('room: walls, door surround, columns, windows, modelled machines and cabinets')
    door = p.get('door')
    if door:
        a, j, d, top = door['half'], door['jamb'], door['depth'], door['lintel']
        model.face([(-X, 0, 0), (-a - j, 0, 0), (-a - j, H, 0), (-X, H, 0)], (0, 0, 1))
        model.face([(a + j, 0, 0), (X, 0, 0), (X, H, 0), (a + j, H, 0)], (0, 0, 1))
        model.aabb((-a - j, 0, -d), (-a, top, 0.15))
        model.aabb((a, 0, -d), (a + j, top, 0.15))
        model.aabb((-a - j - 0.1, top, -d), (a + j + 0.1, H, 0.2))
        ang = math.radians(door['open_deg'])
        dx, dz = -math.cos(ang), math.sin(ang)
        nx, nz = math.sin(ang), math.cos(ang)
        cx = a + a * dx + 0.1 * nx
        cz = 0.15 + a * dz + 0.1 * nz
        model.box((cx, (top - 0.05) / 2, cz), (2 * a, top - 0.05, 0.2), yaw_deg=door['open_deg'])
    else:
        model.face([(-X, 0, 0), (X, 0, 0), (X, H, 0), (-X, H, 0)], (0, 0, 1))
    model.face([(X, 0, Z), (-X, 0, Z), (-X, H, Z), (X, H, Z)], (0, 0, -1))
    for side in (-1, 1):
        x = side * X
        inward = (-side, 0, 0)
        breaks = sorted((zc - w / 2, zc + w / 2, sill, top) for s_, zc, w, sill, top in p.get('windows', [])
                        if s_ == side)
        z = 0.0
        for lo, hi, sill, top in breaks:
            model.face([(x, 0, z), (x, 0, lo), (x, H, lo), (x, H, z)], inward)
            model.face([(x, 0, lo), (x, 0, hi), (x, sill, hi), (x, sill, lo)], inward)
            model.face([(x, top, lo), (x, top, hi), (x, H, hi), (x, H, lo)], inward)
            xr = x + side * 0.2  # the recess
            model.face([(x, sill, lo), (xr, sill, lo), (xr, top, lo), (x, top, lo)], (0, 0, 1))
            model.face([(x, sill, hi), (x, top, hi), (xr, top, hi), (xr, sill, hi)], (0, 0, -1))
            model.face([(x, sill, lo), (x, sill, hi), (xr, sill, hi), (xr, sill, lo)], (0, 1, 0))
            model.face([(x, top, lo), (xr, top, lo), (xr, top, hi), (x, top, hi)], (0, -1, 0))
            model.face([(xr, sill, lo), (xr, sill, hi), (xr, top, hi), (xr, top, lo)], inward)
            z = hi
        model.face([(x, 0, z), (x, 0, Z), (x, H, Z), (x, H, z)], inward)
    for x, z, side in p.get('columns', []):
        model.aabb((x - side / 2, 0, z - side / 2), (x + side / 2, H, z + side / 2), skip=('top', 'bottom'))
    scene_only = Part('room: unmodelled machines and cabinets, pipes, signs (scene only)')
    for cx, cy, cz, sx, sy, sz, yaw, in_model in p.get('boxes', []):
        (model if in_model else scene_only).box((cx, cy, cz), (sx, sy, sz), yaw, skip=('bottom',))
    for a_, b_, r in p.get('pipes', []):
        scene_only.prism(a_, b_, r)
    for lo, hi in p.get('signs', []):
        scene_only.aabb(lo, hi)
    model.write(os.path.join(parts, 'structure.cao'))
    scene_only.write(os.path.join(parts, 'extras.cao'))
    shell = Part('room: floor and ceiling (scene only)')
    shell.face([(-X - 1, 0, -3), (-X - 1, 0, Z), (X + 1, 0, Z), (X + 1, 0, -3)], (0, 1, 0))
    shell.face([(-X - 1, H, -3), (X + 1, H, -3), (X + 1, H, Z), (-X - 1, H, Z)], (0, -1, 0))
    # Behind the door: a chamber, so that the opening shows walls, not the void.
    shell.face([(-X, 0, -3), (X, 0, -3), (X, H, -3), (-X, H, -3)], (0, 0, 1))
    shell.write(os.path.join(parts, 'floor_ceiling.cao'))
    includes_only(os.path.join(root, 'model.cao'), 'room: the partial CAD model given to the tracker',
                  ['parts/structure.cao'])
    includes_only(os.path.join(root, 'scene.cao'), 'room: everything rendered',
                  ['model.cao', 'parts/floor_ceiling.cao', 'parts/extras.cao'])


# -------------------------------------------------------------- warehouse ---
# A storage aisle: x in [-W, W] is free floor; on each side a row of identical
# cabinets (0.9 m wide, 2 m high, 0.6 m deep, two doors each) in groups of
# three between pillars, every 3.1 m along -z. The repetition is the point: a
# match set shifted by one cabinet (0.9 m) or one group (3.1 m) fits the image
# almost as well as the true one, so only the odometry tells them apart.
# The model lacks the floor, the ceiling, the boxes on the cabinets, the door
# labels (printed lines inside the door faces), the floor stripes, the lights
# and the pallets.
WAREHOUSE = dict(W=1.5, H=3.2, cab_w=0.9, cab_h=2.0, cab_d=0.6, per_group=3, pillar=0.4, groups=3,
                 z0=0.0)


def warehouse_layout(W, cab_w, per_group, pillar, groups, z0, **_):
    """Along -z from z0: [pillar, cabinets x per_group] x groups, pillar; returns
    (cabinet z-ranges, pillar z-ranges, far end z)."""
    cabinets, pillars = [], []
    z = z0
    for _g in range(groups):
        pillars.append((z - pillar, z))
        z -= pillar
        for _c in range(per_group):
            cabinets.append((z - cab_w, z))
            z -= cab_w
    pillars.append((z - pillar, z))
    z -= pillar
    return cabinets, pillars, z


def warehouse(root, p=WAREHOUSE, lacks_cabinet=(1, 4)):
    """`lacks_cabinet`: (side index 0/1, cabinet index) of one cabinet the model
    does not have (it was replaced by another make after the CAD was drawn)."""
    parts = os.path.join(root, 'parts')
    os.makedirs(parts, exist_ok=True)
    W, H = p['W'], p['H']
    cw, ch, cd = p['cab_w'], p['cab_h'], p['cab_d']
    cabinets, pillars, z_far = warehouse_layout(**p)
    z_near = p['z0'] + 2.0
    model = Part('warehouse: cabinet rows, pillars, end walls (the partial CAD model)')
    missing = Part('warehouse: the cabinet the model lacks (scene only)')
    for side_i, side in enumerate((-1, 1)):
        front = side * W
        back = side * (W + cd)
        lo_x, hi_x = min(front, back), max(front, back)
        for k, (za, zb) in enumerate(cabinets):
            part = missing if (side_i, k) == tuple(lacks_cabinet) else model
            facing = 'left' if side > 0 else 'right'   # the face towards the aisle
            part.aabb((lo_x, 0, za), (hi_x, ch, zb), skip=tuple({'left', 'right'} - {facing}) + ('bottom',))
            # Two doors, 1.5 cm proud of the front, a 2 cm gap between them.
            t = 0.015
            dx0, dx1 = (front - t, front) if side > 0 else (front, front + t)
            gap, margin = 0.01, 0.02
            zm = 0.5 * (za + zb)
            part.aabb((dx0, 0.1, za + margin), (dx1, ch - margin, zm - gap),
                      skip=('left' if side < 0 else 'right',))
            part.aabb((dx0, 0.1, zm + gap), (dx1, ch - margin, zb - margin),
                      skip=('left' if side < 0 else 'right',))
        for za, zb in pillars:
            px0, px1 = (front - 0.05, back) if side > 0 else (back, front + 0.05)
            model.aabb((min(px0, px1), 0, za), (max(px0, px1), H, zb), skip=('top', 'bottom'))
    # End walls across the aisle, with a dock door opening in the far one.
    model.face([(-W, 0, z_far), (-0.8, 0, z_far), (-0.8, H, z_far), (-W, H, z_far)], (0, 0, 1))
    model.face([(0.8, 0, z_far), (W, 0, z_far), (W, H, z_far), (0.8, H, z_far)], (0, 0, 1))
    model.face([(-0.8, 2.4, z_far), (0.8, 2.4, z_far), (0.8, H, z_far), (-0.8, H, z_far)], (0, 0, 1))
    model.write(os.path.join(parts, 'cabinets.cao'))
    missing.write(os.path.join(parts, 'unmodelled_cabinet.cao'))

    shell = Part('warehouse: floor, ceiling, the dock behind the far wall (scene only)')
    shell.face([(-W - cd, 0, z_far - 3), (-W - cd, 0, z_near), (W + cd, 0, z_near), (W + cd, 0, z_far - 3)], (0, 1, 0))
    shell.face([(-W - cd, H, z_far - 3), (W + cd, H, z_far - 3), (W + cd, H, z_near), (-W - cd, H, z_near)], (0, -1, 0))
    shell.face([(-0.8, 0, z_far - 3), (0.8, 0, z_far - 3), (0.8, H, z_far - 3), (-0.8, H, z_far - 3)], (0, 0, 1))
    shell.face([(-0.8, 0, z_far - 3), (-0.8, H, z_far - 3), (-0.8, H, z_far), (-0.8, 0, z_far)], (1, 0, 0))
    shell.face([(0.8, 0, z_far - 3), (0.8, 0, z_far), (0.8, H, z_far), (0.8, H, z_far - 3)], (-1, 0, 0))
    shell.write(os.path.join(parts, 'floor_ceiling.cao'))

    extras = Part('warehouse: door labels, boxes on the cabinets, floor stripes, lights, pallets (scene only)')
    for side_i, side in enumerate((-1, 1)):
        front = side * (W - 0.015)
        for k, (za, zb) in enumerate(cabinets):
            zm = 0.5 * (za + zb)
            # A printed label near the top of each door: its border runs
            # parallel to the door's edges a few centimetres inside them.
            for z0d, z1d in ((za + 0.02, zm - 0.01), (zm + 0.01, zb - 0.02)):
                lx0, lx1 = sorted((front, front - side * 0.002))
                extras.aabb((lx0, 1.55, z0d + 0.05), (lx1, 1.85, z1d - 0.05))
            if (k * 7 + side_i * 3) % 4 == 0:  # some cabinets carry boxes
                bx = side * (W + 0.3)
                extras.box((bx, ch + 0.15, 0.5 * (za + zb) + 0.1 * side), (0.45, 0.3, 0.5), 8 * side)
        sx = side * (W - 0.2)
        extras.aabb((min(sx, sx - side * 0.08), 0, z_far), (max(sx, sx - side * 0.08), 0.003, z_near))
    for zc in range(0, int(-z_far) + 1, 2):
        extras.aabb((-0.2, H - 0.06, -zc - 0.7), (0.2, H, -zc + 0.7), skip=('top',))
    extras.aabb((-0.9, 0, z_far + 0.2), (-0.1, 0.15, z_far + 1.4))   # a pallet
    extras.aabb((-0.8, 0.15, z_far + 0.3), (-0.2, 0.9, z_far + 1.2))  # its load
    extras.write(os.path.join(parts, 'extras.cao'))

    includes_only(os.path.join(root, 'model.cao'), 'warehouse: the partial CAD model given to the tracker',
                  ['parts/cabinets.cao'])
    includes_only(os.path.join(root, 'scene.cao'), 'warehouse: everything rendered',
                  ['model.cao', 'parts/unmodelled_cabinet.cao', 'parts/floor_ceiling.cao', 'parts/extras.cao'])


if __name__ == '__main__':
    airlock(os.path.join(HERE, 'airlock'))
    corridor(os.path.join(HERE, 'corridor'))
    warehouse(os.path.join(HERE, 'warehouse'))
