# Random evaluation site (bench/eval_sites.py --seeds 550), kept as a test fixture: painted
# (sim --stripes 0.03), its path passes 0.9 m from a panel whose stripe is 15 px wide there
# and whose border is as grey as the panel beside (tests/sim/face_border_test.cc).
name: airlock-550
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 618
  fy: 618
  cx: 319.7
  cy: 242.5
  distortion: [-0.1153, 0.02529, 0.0, 0.0, 0.0]
mount:
  height: 1.143
  tilt_deg: 4.154
path:
  step: 0.134
  frame_period: 0.5
  waypoints:
    - [-0.7798, 3.374, 7.781]
    - [-0.07552, 2.874, -5.822]
    - [0.8842, 2.474, -14.99]
    - [0.01902, 2.074, 2.465]
    - [-0.6522, 2.474, 10.92]
lighting:
  direction: [0.3791, -1, 0.3938]
  ambient: 0.4213
  diffuse: 0.5637
  albedo: [0.2923, 0.8089]
  floor_tile: 0
clutter:
  - {min: [-2.514, 0, 2.074], max: [-1.514, 0.7, 3.574], count: 2, size: [0.2, 0.6], on_floor: true}
  - {min: [1.314, 0, 2.074], max: [2.514, 0.6, 3.574], count: 2, size: [0.2, 0.5], on_floor: true}
