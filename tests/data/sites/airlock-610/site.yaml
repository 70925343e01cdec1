# Random evaluation site (bench/eval_sites.py); not a built-in site.
name: airlock-610
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 539
  fy: 539
  cx: 317.7
  cy: 245.9
  distortion: [-0.07682, 0.00584, 0.0, 0.0, 0.0]
mount:
  height: 1.584
  tilt_deg: 4.825
path:
  step: 0.1392
  frame_period: 0.5
  waypoints:
    - [-1.06, 3.424, 13.32]
    - [-0.1395, 2.924, 1.77]
    - [0.7437, 2.524, -13.98]
    - [0.232, 2.124, -2.339]
    - [-0.7712, 2.524, 7.388]
lighting:
  direction: [0.001257, -1, -0.3749]
  ambient: 0.4116
  diffuse: 0.4667
  albedo: [0.3653, 0.8005]
  floor_tile: 0.5
clutter:
  - {min: [-3.257, 0, 2.124], max: [-2.257, 0.7, 3.624], count: 2, size: [0.2, 0.6], on_floor: true}
  - {min: [2.057, 0, 2.124], max: [3.257, 0.6, 3.624], count: 2, size: [0.2, 0.5], on_floor: true}
