name: corridor-0020-21
description: "skystop falsify case corridor-0020-21 (family corridor)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.2832], yaw_deg: -90}
goal: {position: [8.3217, 0, 1.2832], radius: 0.4}
max_time: 12.5
obstacles:
  - {type: box, center: [3.5382, 0.9727, 2.5], size: [2.7821, 0.2, 5], yaw_deg: -0.357, name: corridor-left}
  - {type: box, center: [6.1656, 0.8524, 2.5], size: [2.6821, 0.2, 5], yaw_deg: -4.802, name: corridor-left-narrowing}
  - {type: box, center: [3.5316, -0.0921, 2.5], size: [2.7821, 0.2, 5], yaw_deg: -0.357, name: corridor-right}
  - {type: box, center: [6.1603, -0.0046, 2.5], size: [2.6821, 0.2, 5], yaw_deg: 4.088, name: corridor-right-narrowing}
