# Built-in site: the door area of a power-plant airlock (after the scene of
# Dhome et al. 1990). model.cao is the partial CAD model given to the tracker
# (walls, door surround, door, two cabinets); scene.cao adds what it lacks
# (floor, ceiling, the chamber behind the door, pipes, an extra locker,
# crates, signs, the door wheel). Geometry: data/sites/make_sites.py.
# World: metres, +y up, floor y = 0; the back wall with the door is z = 0.
name: airlock
model: model.cao
scene: scene.cao
camera:            # OpenCV pinhole + (k1 k2 p1 p2 k3)
  width: 640
  height: 480
  fx: 560
  fy: 560
  cx: 322.5
  cy: 238.0
  distortion: [-0.06, 0.015, 0.0, 0.0, 0.0]
mount:
  height: 1.2      # optical centre above the floor, m
  tilt_deg: 3      # looks slightly down
path:
  step: 0.15         # m per frame
  frame_period: 0.5  # s per frame
  # [x, z, heading_deg]; heading 0 looks along -z (at the door), > 0 turns to +x.
  waypoints:
    - [-0.9, 3.8, 8]
    - [-0.1, 3.3, -4]
    - [0.8, 2.9, -16]
    - [0.1, 2.5, -3]
    - [-0.7, 2.9, 10]
lighting:
  direction: [0.4, -1.0, -0.5]   # the direction light travels
  ambient: 0.45
  diffuse: 0.55
  albedo: [0.3, 0.85]
  floor_tile: 0.6
clutter:           # random boxes not in the model (scaled by --clutter)
  - {min: [-2.9, 0, 2.4], max: [-1.9, 0.7, 3.9], count: 2, size: [0.2, 0.6], on_floor: true}
  - {min: [1.6, 0, 2.4], max: [2.9, 0.6, 3.9], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [-2.9, 0, 0.7], max: [-1.3, 0.5, 1.5], count: 1, size: [0.2, 0.5], on_floor: true}
  - {min: [-3.0, 0.9, 0.006], max: [-0.95, 2.0, 0.012], count: 1, size: [0.15, 0.4], on_floor: false, max_yaw_deg: 0}
  - {min: [0.95, 0.9, 0.006], max: [3.0, 2.0, 0.012], count: 1, size: [0.15, 0.4], on_floor: false, max_yaw_deg: 0}
