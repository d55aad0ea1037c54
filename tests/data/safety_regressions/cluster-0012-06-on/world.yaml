name: cluster-0012-06
description: "skystop falsify case cluster-0012-06 (family cluster)"
bounds: {min: [-3.906, -6.9405, 0], max: [18.094, 7.0595, 6.0285]}
start: {position: [0.094, 0.0595, 1.2059], yaw_deg: 66.97}
goal: {position: [17.594, 6.5595, 5.6285], radius: 0.4}
max_time: 47
obstacles:
  - {type: sphere, center: [0.6945, 0.8064, 1.2059], radius: 0.0882, name: sphere-0}
  - {type: box, center: [0.5751, -1.116, 2.5143], size: [1.0681, 1.0681, 5.0285], yaw_deg: 52.584, name: box-1}
  - {type: sphere, center: [0.6799, -0.2776, 1.2059], radius: 0.2151, name: sphere-2}
