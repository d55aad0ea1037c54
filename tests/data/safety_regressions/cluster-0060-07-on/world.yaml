name: cluster-0060-07
description: "skystop falsify case cluster-0060-07 (family cluster)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 1.1999], yaw_deg: 90}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 13
obstacles:
  - {type: box, center: [0.8204, -0.0085, 2.5], size: [0.6122, 0.6122, 5], yaw_deg: 80.883, name: box-0}
  - {type: box, center: [-0.0643, 1.0884, 2.5], size: [4.0285, 0.2, 5], yaw_deg: 61.313, name: wallpiece-1}
