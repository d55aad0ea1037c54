name: creep-wall-v0.012-a60-y0-corner
description: "a creep too slow for the swept-path rule's absolute 2 cm approach (issue 26); collided with safety on before"
bounds: {min: [-8, -8, 0], max: [8, 8, 5]}
start: {position: [0.0, 0.0, 1.5], yaw_deg: 0}
goal: {position: [-6, 6, 1.5], radius: 0.3}
max_time: 140.0
obstacles:
  - {type: box, center: [0.5500, 0.9526, 2.5], size: [1, 12, 5], yaw_deg: 60}
