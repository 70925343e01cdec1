# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: corridor-564
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 635.3
  fy: 635.3
  cx: 316.4
  cy: 238
  distortion: [-0.08307, 0.02132, 0.0, 0.0, 0.0]
mount:
  height: 1.022
  tilt_deg: -0.2393
path:
  step: 0.1952
  frame_period: 0.5
  waypoints:
    - [0.01545, 1.5, 5.763]
    - [-0.2516, -0.8627, -7.569]
    - [-0.0775, -3.376, 1.273]
    - [-0.00681, -5.645, -1.309]
    - [-0.09247, -7.729, 6.26]
    - [0.1152, -9.94, 2.347]
    - [-0.2158, -10.38, -10.28]
lighting:
  direction: [-0.05478, -1, -0.3616]
  ambient: 0.4891
  diffuse: 0.4522
  albedo: [0.3988, 0.8374]
  floor_tile: 0.5
clutter:
  - {min: [-1.034, 0, -12.38], max: [-0.6537, 0.8, 0], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [0.6537, 0, -12.38], max: [1.034, 0.8, 0], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [1.042, 1, -11.38], max: [1.049, 1.9, 0], count: 2, size: [0.2, 0.5], on_floor: false, max_yaw_deg: 0}
