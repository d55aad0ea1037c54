name: deadend-0007-14
description: "skystop falsify case deadend-0007-14 (family deadend)"
bounds: {min: [-3.9279, -6.9024, 0], max: [18.0721, 7.0976, 6.0051]}
start: {position: [0.0721, 0.0976, 2.4608], yaw_deg: 50.767}
goal: {position: [17.5721, 6.5976, 5.6051], radius: 0.4}
max_time: 90
obstacles:
  - {type: box, center: [0.2221, 0.831, 2.5025], size: [0.2, 3.1706, 5.0051], yaw_deg: 48.211, name: end-wall}
  - {type: box, center: [-2.5983, -0.0957, 2.5025], size: [4.9408, 0.2, 5.0051], yaw_deg: 48.211, name: side-left}
  - {type: box, center: [-0.3834, -2.0753, 2.5025], size: [4.9408, 0.2, 5.0051], yaw_deg: 48.211, name: side-right}
