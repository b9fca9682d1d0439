name: coloured_pillars
description: >
  The colour-search course world: a square arena with four pillars (radius 0.15 m, height
  0.5 m) and the robot at the origin.
floor: {size: [4.0, 4.0], colour: [0.55, 0.55, 0.55]}
walls:
  - {start: [-2, -2], end: [2, -2], height: 0.4, colour: [0.8, 0.78, 0.72]}
  - {start: [2, -2], end: [2, 2], height: 0.4, colour: [0.8, 0.78, 0.72]}
  - {start: [2, 2], end: [-2, 2], height: 0.4, colour: [0.8, 0.78, 0.72]}
  - {start: [-2, 2], end: [-2, -2], height: 0.4, colour: [0.8, 0.78, 0.72]}
cylinders:
  - {name: turquoise, position: [-0.6, -0.6], radius: 0.15, height: 0.5, colour: turquoise}
  - {name: green, position: [-0.6, 0.6], radius: 0.15, height: 0.5, colour: green}
  - {name: blue, position: [0.6, -0.6], radius: 0.15, height: 0.5, colour: blue}
  - {name: red, position: [0.6, 0.6], radius: 0.15, height: 0.5, colour: red}
spawn: {x: 0.0, y: 0.0, yaw: 0.0}
