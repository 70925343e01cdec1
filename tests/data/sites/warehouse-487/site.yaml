# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: warehouse-487
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 613.7
  fy: 613.7
  cx: 324.1
  cy: 241.2
  distortion: [-0.08224, 0.02804, 0.0, 0.0, 0.0]
mount:
  height: 0.9491
  tilt_deg: 5.517
path:
  step: 0.2115
  frame_period: 0.5
  waypoints:
    - [0.2269, 1.6, -5.91]
    - [0.02921, -0.557, 4.202]
    - [-0.4551, -2.797, -0.5002]
    - [0.2728, -4.91, -9.99]
lighting:
  direction: [-0.4295, -1, -0.4263]
  ambient: 0.529
  diffuse: 0.5547
  albedo: [0.3868, 0.8594]
  floor_tile: 0.6
clutter:
  - {min: [-1.48, 0, -6.51], max: [-1.03, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
  - {min: [1.03, 0, -6.51], max: [1.48, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
