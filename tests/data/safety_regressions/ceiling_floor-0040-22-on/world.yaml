name: ceiling_floor-0040-22
description: "skystop falsify case ceiling_floor-0040-22 (family ceiling_floor)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 0.6583], yaw_deg: 0}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 11.5
obstacles:
  - {type: box, center: [0, 0, 1.5184], size: [6, 6, 0.3], yaw_deg: 0, name: ceiling}
