name: pole-0000-06
description: "skystop falsify case pole-0000-06 (family pole)"
bounds: {min: [-3.9489, -6.9976, 0], max: [18.0511, 7.0024, 6.097]}
start: {position: [0.0511, 0.0024, 1.2955], yaw_deg: 143.972}
goal: {position: [17.5511, 6.5024, 5.697], radius: 0.4}
max_time: 45.5
obstacles:
  - {type: box, center: [0.7491, 0.1856, 2.5485], size: [0.2019, 0.2019, 5.097], yaw_deg: 76.41, name: block}
