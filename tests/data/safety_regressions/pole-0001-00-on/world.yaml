name: pole-0001-00
description: "skystop falsify case pole-0001-00 (family pole)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 2.0211], yaw_deg: 180}
goal: {position: [6.4642, 0, 2.0211], radius: 0.4}
max_time: 11
obstacles:
  - {type: box, center: [5.8781, 0.0784, 2.5], size: [0.2932, 0.2932, 5], yaw_deg: 75.846, name: block}
