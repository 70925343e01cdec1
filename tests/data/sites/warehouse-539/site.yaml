# Random evaluation site (bench/eval_sites.py --seeds 539), kept as a test fixture: its aisle
# looks alike from both ends, and the model lacks one end, so one image can favour the
# half-turn copy of the truth (tests/sim/integrity_test.cc).
name: warehouse-539
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 509.3
  fy: 509.3
  cx: 323
  cy: 245.9
  distortion: [-0.03393, 0.02537, 0.0, 0.0, 0.0]
mount:
  height: 1.464
  tilt_deg: 1.703
path:
  step: 0.2247
  frame_period: 0.5
  waypoints:
    - [0.1204, 1.6, -0.2195]
    - [0.2818, -0.4577, 9.183]
    - [0.002296, -1.876, 9.931]
lighting:
  direction: [-0.3546, -1, 0.04813]
  ambient: 0.4802
  diffuse: 0.506
  albedo: [0.3135, 0.8991]
  floor_tile: 0.5
clutter:
  - {min: [-1.19, 0, -3.476], max: [-0.7397, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
  - {min: [0.7397, 0, -3.476], max: [1.19, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
