name: pole-0002-20
description: "skystop falsify case pole-0002-20 (family pole)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.07], yaw_deg: 0}
goal: {position: [5.2338, 0, 1.07], radius: 0.4}
max_time: 8.5
obstacles:
  - {type: cylinder, base: [4.2205, -0.3225, 0], radius: 0.2784, height: 5, name: pole}
