name: wall-0010-17
description: "skystop falsify case wall-0010-17 (family wall)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.0131], yaw_deg: 180}
goal: {position: [5.7796, 0, 1.0131], radius: 0.4}
max_time: 9.5
obstacles:
  - {type: box, center: [5.2772, 0.7334, 2.5], size: [9.8007, 0.1658, 5], yaw_deg: -87.28, name: wall}
