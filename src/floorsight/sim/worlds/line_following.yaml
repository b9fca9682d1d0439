name: line_following
description: >
  An 8 x 8 m yellow floor with a curving magenta line and a red finish box at its end.
  Default spawn (2.4, -2.5, yaw 3.14), on the line, facing along it.
floor: {size: [8.0, 8.0], colour: yellow}
walls:
  - {start: [-4, -4], end: [4, -4], height: 0.3}
  - {start: [4, -4], end: [4, 4], height: 0.3}
  - {start: [4, 4], end: [-4, 4], height: 0.3}
  - {start: [-4, 4], end: [-4, -4], height: 0.3}
lines:
  - points: [[3.2, -2.5], [1.6, -2.5], [0.2, -2.3], [-1.1, -1.6], [-1.9, -0.3],
             [-1.7, 1.1], [-0.6, 2.1], [0.8, 2.2], [1.6, 1.3], [1.5, 0.2], [2.4, -0.6]]
    width: 0.05
    colour: magenta
    smooth: true
boxes:
  - {name: finish, kind: finish, position: [2.75, -0.95], size: [0.4, 0.4, 0.002], yaw: -0.785,
     colour: red}
spawn: {x: 2.4, y: -2.5, yaw: 3.14}
