# Random evaluation site (bench/eval_sites.py --seeds 560), kept as a test fixture: at frame
# 9 of its run with seed 1061 the pose slides 7.6 cm along the corridor on a match that is not
# among its longest (tests/sim/integrity_test.cc, leave-one-out over the strongest matches).
name: corridor-560
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 602.1
  fy: 602.1
  cx: 314.5
  cy: 242.9
  distortion: [-0.1195, 0.02799, 0.0, 0.0, 0.0]
mount:
  height: 1.499
  tilt_deg: 5.884
path:
  step: 0.2745
  frame_period: 0.5
  waypoints:
    - [0.2031, 1.5, 3.008]
    - [-0.29, -0.5879, -1.74]
    - [-0.4162, -3.029, -10.41]
    - [0.2119, -5.849, 0.4824]
    - [0.2518, -8.521, -5.691]
    - [0.2334, -9.652, 3.91]
lighting:
  direction: [-0.302, -1, 0.424]
  ambient: 0.5285
  diffuse: 0.5862
  albedo: [0.252, 0.8684]
  floor_tile: 0.6
clutter:
  - {min: [-1.124, 0, -11.65], max: [-0.7443, 0.8, 0], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [0.7443, 0, -11.65], max: [1.124, 0.8, 0], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [1.132, 1, -10.65], max: [1.139, 1.9, 0], count: 2, size: [0.2, 0.5], on_floor: false, max_yaw_deg: 0}
