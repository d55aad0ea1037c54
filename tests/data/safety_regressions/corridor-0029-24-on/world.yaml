name: corridor-0029-24
description: "skystop falsify case corridor-0029-24 (family corridor)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.516], yaw_deg: 0}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 14.5
obstacles:
  - {type: box, center: [5.5077, -1.5308, 2.5], size: [5.5498, 0.2, 5], yaw_deg: -28.408, name: corridor-left}
  - {type: box, center: [10.2208, -4.165, 2.5], size: [5.4498, 0.2, 5], yaw_deg: -29.98, name: corridor-left-narrowing}
  - {type: box, center: [4.8872, -2.6781, 2.5], size: [5.5498, 0.2, 5], yaw_deg: -28.408, name: corridor-right}
  - {type: box, center: [9.6714, -5.1807, 2.5], size: [5.4498, 0.2, 5], yaw_deg: -26.835, name: corridor-right-narrowing}
