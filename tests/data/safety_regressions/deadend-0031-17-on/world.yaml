name: deadend-0031-17
description: "skystop falsify case deadend-0031-17 (family deadend)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 2.3684], yaw_deg: 0}
goal: {position: [10.6186, 0, 2.3684], radius: 0.4}
max_time: 14.5
obstacles:
  - {type: box, center: [9.9259, 0.3459, 2.5], size: [0.2, 3.6201, 5], yaw_deg: -13.134, name: end-wall}
  - {type: box, center: [6.3445, 2.9375, 2.5], size: [7.9532, 0.2, 5], yaw_deg: -13.134, name: side-left}
  - {type: box, center: [5.5674, -0.393, 2.5], size: [7.9532, 0.2, 5], yaw_deg: -13.134, name: side-right}
