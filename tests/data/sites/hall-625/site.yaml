# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: hall-625
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 649.6
  fy: 649.6
  cx: 317
  cy: 241.3
  distortion: [-0.1092, 0.01217, 0.0, 0.0, 0.0]
mount:
  height: 1.189
  tilt_deg: -0.9321
path:
  step: 0.2712
  frame_period: 0.5
  waypoints:
    - [2.298, 10.96, 12.57]
    - [1.97, 9.066, 11.47]
    - [2.135, 7.225, -12.5]
    - [1.897, 5.383, -12.59]
lighting:
  direction: [0.2007, -1, 0.2329]
  ambient: 0.5118
  diffuse: 0.5977
  albedo: [0.3605, 0.8728]
  floor_tile: 0
clutter:
  - {min: [-4.919, 0, 0.5], max: [-3.519, 0.9, 11.46], count: 3, size: [0.25, 0.7], on_floor: true}
  - {min: [3.519, 0, 0.5], max: [4.919, 0.9, 11.46], count: 3, size: [0.25, 0.7], on_floor: true}
