name: pole-0001-14
description: "skystop falsify case pole-0001-14 (family pole)"
bounds: {min: [-3.9674, -6.9805, 0], max: [18.0326, 7.0195, 6.0248]}
start: {position: [0.0326, 0.0195, 1.8481], yaw_deg: 34.353}
goal: {position: [17.5326, 6.5195, 5.6248], radius: 0.4}
max_time: 73
obstacles:
  - {type: box, center: [0.6226, 0.4818, 2.5124], size: [0.3271, 0.3271, 5.0248], yaw_deg: 89.974, name: block}
