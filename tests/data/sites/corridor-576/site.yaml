# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: corridor-576
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 602.9
  fy: 602.9
  cx: 321.1
  cy: 239.9
  distortion: [-0.1198, 0.0272, 0.0, 0.0, 0.0]
mount:
  height: 1.103
  tilt_deg: 7.085
path:
  step: 0.245
  frame_period: 0.5
  waypoints:
    - [0.1631, 1.5, 8.507]
    - [0.232, -0.6437, -4.546]
    - [-0.4365, -3.138, 4.672]
    - [-0.04373, -5.95, 11.54]
    - [-0.005562, -8.438, 4.908]
    - [-0.3564, -10.75, -5.373]
    - [-0.0625, -13.57, 3.64]
    - [0.3613, -13.99, -11.67]
lighting:
  direction: [0.1293, -1, -0.1726]
  ambient: 0.4898
  diffuse: 0.5722
  albedo: [0.3195, 0.8517]
  floor_tile: 0
clutter:
  - {min: [-1.1, 0, -15.99], max: [-0.7198, 0.8, 0], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [0.7198, 0, -15.99], max: [1.1, 0.8, 0], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [1.108, 1, -14.99], max: [1.115, 1.9, 0], count: 2, size: [0.2, 0.5], on_floor: false, max_yaw_deg: 0}
