# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: warehouse-639
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 591.6
  fy: 591.6
  cx: 321.4
  cy: 238.7
  distortion: [-0.04176, 0.01078, 0.0, 0.0, 0.0]
mount:
  height: 0.8205
  tilt_deg: 7.883
path:
  step: 0.1942
  frame_period: 0.5
  waypoints:
    - [-0.3404, 1.6, -7.667]
    - [0.1812, -0.9033, 1.106]
    - [-0.02754, -1.75, -5.639]
lighting:
  direction: [0.2882, -1, 0.3733]
  ambient: 0.4529
  diffuse: 0.4828
  albedo: [0.258, 0.8862]
  floor_tile: 0.6
clutter:
  - {min: [-1.729, 0, -3.35], max: [-1.279, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
  - {min: [1.279, 0, -3.35], max: [1.729, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
