# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: hall-641
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 526.5
  fy: 526.5
  cx: 314.2
  cy: 234.9
  distortion: [-0.02681, 0.02289, 0.0, 0.0, 0.0]
mount:
  height: 1.225
  tilt_deg: 4.887
path:
  step: 0.273
  frame_period: 0.5
  waypoints:
    - [0.3336, 7.143, 11.51]
    - [-0.3182, 6.245, -12.9]
    - [0.2484, 5.372, 2.399]
    - [-0.05925, 4.5, -10.23]
lighting:
  direction: [0.4063, -1, -0.1227]
  ambient: 0.4575
  diffuse: 0.5973
  albedo: [0.3002, 0.8695]
  floor_tile: 0
clutter:
  - {min: [-6.331, 0, 0.5], max: [-4.931, 0.9, 7.643], count: 3, size: [0.25, 0.7], on_floor: true}
  - {min: [4.931, 0, 0.5], max: [6.331, 0.9, 7.643], count: 3, size: [0.25, 0.7], on_floor: true}
