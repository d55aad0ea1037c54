name: wall
bounds: {min: [-2, -6, 0], max: [14, 6, 5]}
start: {position: [0, 0, 1.5], yaw_deg: 0}
goal: {position: [12, 0, 1.5], radius: 0.5}
max_time: 12
obstacles:
  - {type: box, center: [6, 0, 2.5], size: [0.4, 10, 5], name: wall}
