name: dense
bounds: {min: [-10, -10, 0], max: [10, 10, 5]}
start: {position: [-9, 0, 1], yaw_deg: 0}
goal: {position: [9, 0, 1], radius: 0.5}
generators:
  - {type: forest, seed: 1, region: {min: [-9, -9], max: [9, 9]}, count: 100000, radius: [0.1, 0.2], height: 5, min_gap: 0}
