# Built-in site: a plant corridor, 2.4 m wide and 2.6 m high, pillars every
# 4 m, recessed doors, an end wall with a door. model.cao holds the walls,
# pillars and door recesses; scene.cao adds floor, ceiling, skirting, ceiling
# lights, signs, a bin, an extinguisher. Geometry: data/sites/make_sites.py.
# World: metres, +y up, floor y = 0; the corridor runs along -z.
name: corridor
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 520
  fy: 520
  cx: 318.0
  cy: 241.5
  distortion: [-0.1, 0.03, 0.0, 0.0, 0.0]
mount:
  height: 1.1
  tilt_deg: 0
path:
  step: 0.2
  frame_period: 0.5
  waypoints:
    - [0.3, 1.5, 8]
    - [-0.3, -1.0, -10]
    - [0.35, -3.5, 10]
    - [-0.2, -6.0, -6]
lighting:
  direction: [0.1, -1.0, 0.2]
  ambient: 0.5
  diffuse: 0.5
  albedo: [0.35, 0.9]
  floor_tile: 0.5
clutter:
  - {min: [-1.18, 0, -11.0], max: [-0.8, 0.8, -4.5], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [0.8, 0, -11.0], max: [1.18, 0.8, -5.0], count: 2, size: [0.2, 0.5], on_floor: true}
  - {min: [1.188, 1.0, -3.8], max: [1.195, 1.9, -0.3], count: 2, size: [0.2, 0.5], on_floor: false, max_yaw_deg: 0}
