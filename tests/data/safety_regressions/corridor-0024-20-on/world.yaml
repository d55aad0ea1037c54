name: corridor-0024-20
description: "skystop falsify case corridor-0024-20 (family corridor)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.9481], yaw_deg: -90}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 10.5
obstacles:
  - {type: box, center: [0.4439, 3.4553, 2.5], size: [3.8508, 0.2, 5], yaw_deg: -75.53, name: corridor-left}
  - {type: box, center: [-0.3224, 7.0723, 2.5], size: [3.7508, 0.2, 5], yaw_deg: -80.478, name: corridor-left-narrowing}
  - {type: box, center: [2.1566, 3.8972, 2.5], size: [3.8508, 0.2, 5], yaw_deg: -75.53, name: corridor-right}
  - {type: box, center: [1.077, 7.4334, 2.5], size: [3.7508, 0.2, 5], yaw_deg: -70.583, name: corridor-right-narrowing}
