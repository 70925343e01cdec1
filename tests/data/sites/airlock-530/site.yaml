# Random evaluation site (bench/eval_sites.py --seeds 530), kept as a test fixture: its path
# comes within arm's length of a plain wall, where the camera sees 0-2 segments
# (tests/sim/integrity_test.cc, dead reckoning through a blank view).
name: airlock-530
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 625.7
  fy: 625.7
  cx: 315.3
  cy: 243.7
  distortion: [-0.01985, 0.02374, 0.0, 0.0, 0.0]
mount:
  height: 1.192
  tilt_deg: 3.518
path:
  step: 0.154
  frame_period: 0.5
  waypoints:
    - [-0.9531, 3.25, 9.577]
    - [0.003935, 2.75, 0.1502]
    - [0.9221, 2.35, -13.07]
    - [0.1973, 1.95, -5.401]
    - [-0.6889, 2.35, 10.3]
lighting:
  direction: [0.2436, -1, 0.06478]
  ambient: 0.4175
  diffuse: 0.4752
  albedo: [0.3319, 0.8449]
  floor_tile: 0
clutter:
  - {min: [-2.789, 0, 1.95], max: [-1.789, 0.7, 3.45], count: 2, size: [0.2, 0.6], on_floor: true}
  - {min: [1.589, 0, 1.95], max: [2.789, 0.6, 3.45], count: 2, size: [0.2, 0.5], on_floor: true}
