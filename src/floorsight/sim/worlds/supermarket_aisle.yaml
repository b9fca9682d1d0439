name: supermarket_aisle
description: >
  A supermarket aisle: a dark, glossy floor that mirrors the ceiling lamps, shelves on both
  sides with coloured goods, painted floor marks, and litter of mixed kinds scattered with a
  seed.
floor:
  size: [11.0, 3.4]
  colour: [0.1, 0.1, 0.11]
  texture: speckle
  texture_colour: [0.2, 0.2, 0.21]
  reflectance: 0.45
  specular: 0.6
  shininess: 0.8
sky: [0.05, 0.05, 0.06]
ambient: 0.25
walls:
  - {start: [-5.5, -1.7], end: [5.5, -1.7], height: 2.0, colour: [0.75, 0.75, 0.7]}
  - {start: [5.5, -1.7], end: [5.5, 1.7], height: 2.0, colour: [0.75, 0.75, 0.7]}
  - {start: [5.5, 1.7], end: [-5.5, 1.7], height: 2.0, colour: [0.75, 0.75, 0.7]}
  - {start: [-5.5, 1.7], end: [-5.5, -1.7], height: 2.0, colour: [0.75, 0.75, 0.7]}
boxes:
  # Shelves: long grey units on both sides, with coloured goods on their faces.
  - {name: shelf_left, kind: shelf, position: [0.0, 1.35], size: [10.0, 0.5, 1.8],
     colour: [0.62, 0.62, 0.64]}
  - {name: shelf_right, kind: shelf, position: [0.0, -1.35], size: [10.0, 0.5, 1.8],
     colour: [0.62, 0.62, 0.64]}
  - {name: goods_l1, kind: shelf, position: [-3.0, 1.08], size: [1.6, 0.04, 0.3], colour: [0.9, 0.3, 0.1]}
  - {name: goods_l2, kind: shelf, position: [0.0, 1.08], size: [1.8, 0.04, 0.25], colour: [0.95, 0.95, 0.95]}
  - {name: goods_l3, kind: shelf, position: [3.0, 1.08], size: [1.6, 0.04, 0.3], colour: [0.2, 0.4, 0.9]}
  - {name: goods_r1, kind: shelf, position: [-2.5, -1.08], size: [1.8, 0.04, 0.28], colour: [0.95, 0.9, 0.2]}
  - {name: goods_r2, kind: shelf, position: [1.0, -1.08], size: [2.0, 0.04, 0.3], colour: [0.9, 0.9, 0.88]}
  - {name: goods_r3, kind: shelf, position: [3.8, -1.08], size: [1.2, 0.04, 0.25], colour: [0.1, 0.7, 0.3]}
lines:
  # Painted floor marks: white edge lines along the shelves and a yellow crossing band.
  - {points: [[-5.0, 0.95], [5.0, 0.95]], width: 0.05, colour: white, kind: marking}
  - {points: [[-5.0, -0.95], [5.0, -0.95]], width: 0.05, colour: white, kind: marking}
  - {points: [[1.8, -0.95], [1.8, 0.95]], width: 0.08, colour: yellow, kind: marking}
lamps:
  - {position: [-4.0, 0.0, 3.0], intensity: 0.45}
  - {position: [-2.0, 0.0, 3.0], intensity: 0.45}
  - {position: [0.0, 0.0, 3.0], intensity: 0.45}
  - {position: [2.0, 0.0, 3.0], intensity: 0.45}
  - {position: [4.0, 0.0, 3.0], intensity: 0.45}
scatter_garbage:
  count: 15
  region: [[-4.0, -0.75], [4.2, 0.75]]
  min_spacing: 0.4
  seed: 0
spawn: {x: -4.8, y: 0.0, yaw: 0.0}
