name: slow-graze
description: a pole whose surface is 0.1 m off the flight line; at 0.3 m/s the paper's C_stop lets the hull clip it
bounds: {min: [-6, -4, 0], max: [6, 4, 4]}
start: {position: [-2.5, 0, 1.5], yaw_deg: 0}
goal: {position: [5, 3, 1.5], radius: 0.5}
max_time: 14
obstacles:
  - {type: cylinder, base: [0, 0.2, 0], radius: 0.1, height: 4, name: pole, tag: pillar}
