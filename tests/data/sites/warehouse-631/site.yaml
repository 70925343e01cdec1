# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: warehouse-631
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 608.4
  fy: 608.4
  cx: 318.1
  cy: 236.5
  distortion: [-0.04792, 0.02791, 0.0, 0.0, 0.0]
mount:
  height: 1.283
  tilt_deg: 7.721
path:
  step: 0.2936
  frame_period: 0.5
  waypoints:
    - [0.4423, 1.6, -3.129]
    - [0.2129, -0.5738, 4.021]
    - [-0.02791, -3.128, -3.424]
    - [0.1494, -5.671, -3.384]
    - [0.1175, -7.813, -7.071]
    - [0.5082, -9.838, 1.861]
    - [-0.1431, -12.03, 5.015]
    - [0.136, -14.11, -2.139]
    - [0.09884, -16.03, 8.281]
lighting:
  direction: [0.01501, -1, -0.3032]
  ambient: 0.447
  diffuse: 0.541
  albedo: [0.3997, 0.8545]
  floor_tile: 0
clutter:
  - {min: [-1.682, 0, -17.63], max: [-1.232, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
  - {min: [1.232, 0, -17.63], max: [1.682, 0.7, 1], count: 2, size: [0.2, 0.45], on_floor: true}
