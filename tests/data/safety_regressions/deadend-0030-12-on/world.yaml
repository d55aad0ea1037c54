name: deadend-0030-12
description: "skystop falsify case deadend-0030-12 (family deadend)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 2.4874], yaw_deg: 180}
goal: {position: [17.5, 6.5, 5.6], radius: 0.4}
max_time: 12.5
obstacles:
  - {type: box, center: [1.8312, -0.6487, 2.5], size: [0.2, 2.3568, 5], yaw_deg: -8.646, name: end-wall}
  - {type: box, center: [-1.3816, 0.9307, 2.5], size: [6.6275, 0.2, 5], yaw_deg: -8.646, name: side-left}
  - {type: box, center: [-1.7058, -1.2017, 2.5], size: [6.6275, 0.2, 5], yaw_deg: -8.646, name: side-right}
