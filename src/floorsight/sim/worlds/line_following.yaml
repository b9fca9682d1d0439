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
  # Straights joined by 1.6 m-radius bends (a camera that looks ~0.35 m ahead cuts a bend of
  # radius R by about 0.35^2 / 2R: 4 cm here).
  - points: [[3.2, -2.5], [-2.6, -2.5], [-2.6, 2.6], [2.6, 2.6], [2.6, -0.85]]
    fillet: 1.6
    width: 0.05
    colour: magenta
boxes:
  - {name: finish, kind: finish, position: [2.6, -0.85], size: [0.4, 0.4, 0.002], colour: red}
spawn: {x: 2.4, y: -2.5, yaw: 3.14}
