name: ceiling_floor-0040-02
description: "skystop falsify case ceiling_floor-0040-02 (family ceiling_floor)"
bounds: {min: [-4, -7, 0], max: [18, 7, 6]}
start: {position: [0, 0, 0.5406], yaw_deg: 0}
goal: {position: [-3.5, -6.5, 0.5], radius: 0.4}
max_time: 8.5
obstacles:
  - {type: box, center: [7, 0, 5.85], size: [22, 14, 0.3], yaw_deg: 0, name: roof}
