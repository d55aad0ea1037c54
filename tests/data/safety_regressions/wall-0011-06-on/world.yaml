name: wall-0011-06
description: "skystop falsify case wall-0011-06 (family wall)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 2.4027], yaw_deg: 0}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 9.5
obstacles:
  - {type: box, center: [5.4908, 1.3386, 2.5], size: [10.2966, 0.2874, 5], yaw_deg: 16.049, name: wall}
