# Built-in site: a storage aisle with repetitive structure. Two rows of
# identical cabinets (0.9 m wide, two doors each) in groups of three between
# pillars every 3.1 m; one cabinet is missing from the model; the model lacks
# the floor, ceiling, door labels, boxes on the cabinets, floor stripes, lights
# and a pallet. Geometry: data/sites/make_sites.py.
# World: metres, +y up, floor y = 0; the aisle runs along -z, x in [-1.5, 1.5].
name: warehouse
model: model.cao
scene: scene.cao
camera:
  width: 640
  height: 480
  fx: 500
  fy: 500
  cx: 321.0
  cy: 239.0
  distortion: [-0.08, 0.02, 0.0, 0.0, 0.0]
mount:
  height: 1.0
  tilt_deg: 4
path:
  step: 0.2
  frame_period: 0.5
  waypoints:
    - [0.2, 1.6, -6]
    - [-0.3, -1.5, 8]
    - [0.35, -4.5, -10]
    - [-0.2, -7.5, 6]
    - [0.1, -7.2, 0]
lighting:
  direction: [0.2, -1.0, 0.3]
  ambient: 0.5
  diffuse: 0.5
  albedo: [0.4, 0.85]
  floor_tile: 0
clutter:
  - {min: [-1.45, 0, -9.5], max: [-0.95, 0.7, 1.0], count: 2, size: [0.2, 0.45], on_floor: true}
  - {min: [0.95, 0, -9.5], max: [1.45, 0.7, 1.0], count: 2, size: [0.2, 0.45], on_floor: true}
