name: creep-wall-v0.015-a10-y45-corner
description: "a creep too slow for the swept-path rule's absolute 2 cm approach (issue 26); collided with safety on before"
bounds: {min: [-8, -8, 0], max: [8, 8, 5]}
start: {position: [0.0, 0.0, 1.5], yaw_deg: 45}
goal: {position: [-6, 6, 1.5], radius: 0.3}
max_time: 80.6
obstacles:
  - {type: box, center: [1.0833, 0.1910, 2.5], size: [1, 12, 5], yaw_deg: 10}
