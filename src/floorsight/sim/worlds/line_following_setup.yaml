name: line_following_setup
description: >
  A long thin track with a straight magenta line down the middle; the robot starts beside
  it, at an angle, and has to converge onto it.
floor: {size: [6.0, 1.6], colour: yellow}
walls:
  - {start: [-3, -0.8], end: [3, -0.8], height: 0.3}
  - {start: [3, -0.8], end: [3, 0.8], height: 0.3}
  - {start: [3, 0.8], end: [-3, 0.8], height: 0.3}
  - {start: [-3, 0.8], end: [-3, -0.8], height: 0.3}
lines:
  - {points: [[-2.8, 0.0], [2.8, 0.0]], width: 0.05, colour: magenta}
spawn: {x: -2.4, y: 0.3, yaw: -0.35}
