name: creep-ground-v0.005-centre
description: "a creep too slow for the swept-path rule's absolute 2 cm approach (issue 26); collided with safety on before"
bounds: {min: [-8, -8, 0], max: [8, 8, 5]}
start: {position: [0.05, 0.05, 0.6], yaw_deg: 0}
goal: {position: [-6, 6, 1.5], radius: 0.3}
max_time: 160.0
