name: creep-wall-v0.015-a60-y45-centre
description: "a creep too slow for the swept-path rule's absolute 2 cm approach (issue 26); collided with safety on before"
bounds: {min: [-8, -8, 0], max: [8, 8, 5]}
start: {position: [0.05, 0.05, 1.5], yaw_deg: 45}
goal: {position: [-6, 6, 1.5], radius: 0.3}
max_time: 120.0
obstacles:
  - {type: box, center: [0.6000, 1.0026, 2.5], size: [1, 12, 5], yaw_deg: 60}
