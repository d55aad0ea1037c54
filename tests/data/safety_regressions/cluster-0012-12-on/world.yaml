name: cluster-0012-12
description: "skystop falsify case cluster-0012-12 (family cluster)"
bounds: {min: [-3.9249, -6.9906, 0], max: [18.0751, 7.0094, 6.005]}
start: {position: [0.0751, 0.0094, 2.3557], yaw_deg: -103.805}
goal: {position: [17.5751, 6.5094, 5.605], radius: 0.4}
max_time: 95
obstacles:
  - {type: box, center: [0.863, -0.2435, 2.5025], size: [0.6396, 0.6396, 5.005], yaw_deg: 74.948, name: box-0}
  - {type: box, center: [0.0517, 1.0505, 2.5025], size: [1.8427, 0.2, 5.005], yaw_deg: 54.668, name: wallpiece-1}
  - {type: sphere, center: [1.1235, -0.7545, 2.3557], radius: 0.1459, name: sphere-2}
