name: corridor-0022-03
description: "skystop falsify case corridor-0022-03 (family corridor)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.913], yaw_deg: 90}
goal: {position: [9.6344, 0, 1.913], radius: 0.4}
max_time: 14.5
obstacles:
  - {type: box, center: [6.9913, 1.4545, 2.5], size: [8.2627, 0.2, 5], yaw_deg: -5.805, name: corridor-left}
  - {type: box, center: [6.8026, -0.4018, 2.5], size: [8.2627, 0.2, 5], yaw_deg: -5.805, name: corridor-right}
