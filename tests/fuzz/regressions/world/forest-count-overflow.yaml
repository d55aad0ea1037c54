name: overflow
bounds: {min: [-10, -10, 0], max: [10, 10, 5]}
start: {position: [-8, 0, 1.5], yaw_deg: 0}
goal: {position: [8, 0, 1.5], radius: 1.0}
generators:
  - {type: forest, seed: 1, region: {min: [-1.7e308, -1.7e308], max: [1.7e308, 1.7e308]}, density: 1e300, radius: [0.1, 0.2], height: 3, min_gap: 1}
  - {type: forest, seed: 1, region: {min: [0, 0], max: [1, 1]}, density: 1e300, radius: [0.1, 0.2], height: 3, min_gap: 1}
