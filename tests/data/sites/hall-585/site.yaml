# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: hall-585
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 462.5
  fy: 462.5
  cx: 322.6
  cy: 236.3
  distortion: [-0.04536, 0.01111, 0.0, 0.0, 0.0]
mount:
  height: 1.411
  tilt_deg: 2.12
path:
  step: 0.2306
  frame_period: 0.5
  waypoints:
    - [-0.2976, 8.05, 6.186]
    - [-0.3578, 6.843, 0.8835]
    - [-0.3526, 5.671, 19.68]
    - [-0.2775, 4.5, 18.51]
lighting:
  direction: [-0.4508, -1, -0.1117]
  ambient: 0.4718
  diffuse: 0.56
  albedo: [0.3877, 0.8947]
  floor_tile: 0.6
clutter:
  - {min: [-6.374, 0, 0.5], max: [-4.974, 0.9, 8.55], count: 3, size: [0.25, 0.7], on_floor: true}
  - {min: [4.974, 0, 0.5], max: [6.374, 0.9, 8.55], count: 3, size: [0.25, 0.7], on_floor: true}
