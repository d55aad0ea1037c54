name: cluster-0060-24
description: "skystop falsify case cluster-0060-24 (family cluster)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.4773], yaw_deg: 180}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 11
obstacles:
  - {type: box, center: [5.3151, -0.2056, 2.5], size: [0.4301, 0.4301, 5], yaw_deg: 33.637, name: box-0}
  - {type: sphere, center: [4.8795, 0.9084, 1.4773], radius: 0.4832, name: sphere-1}
