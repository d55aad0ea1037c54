name: hidden-0050-00
description: "skystop falsify case hidden-0050-00 (family hidden)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.3314], yaw_deg: 0}
goal: {position: [2.4367, 1.3243, 1.3314], radius: 0.4}
max_time: 16.5
obstacles:
  - {type: box, center: [0.2035, 0.8867, 2.5], size: [4.407, 0.2, 5], yaw_deg: 0, name: wall}
  - {type: cylinder, base: [2.8393, 0.9646, 0], radius: 0.068, height: 5, name: pillar}
