name: hidden-0050-22
description: "skystop falsify case hidden-0050-22 (family hidden)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.1905], yaw_deg: 0}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 20
obstacles:
  - {type: box, center: [0.3341, -0.8122, 2.5], size: [4.6683, 0.2, 5], yaw_deg: 0, name: wall}
  - {type: cylinder, base: [2.0898, -0.8577, 0], radius: 0.1207, height: 5, name: pillar}
