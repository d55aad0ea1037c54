name: hidden-0011-09
description: "skystop falsify case hidden-0011-09 (family hidden)"
bounds: {min: [-3.9483, -6.9821, 0], max: [18.0517, 7.0179, 6.0366]}
start: {position: [0.0517, 0.0179, 1.26], yaw_deg: 13.638}
goal: {position: [17.5517, 6.5179, 5.6366], radius: 0.4}
max_time: 90
obstacles:
  - {type: box, center: [-0.4749, 0.5866, 2.5183], size: [2.9469, 0.2, 5.0366], yaw_deg: 0, name: wall}
  - {type: cylinder, base: [1.7758, 0.6144, 0], radius: 0.056, height: 5.0366, name: pillar}
