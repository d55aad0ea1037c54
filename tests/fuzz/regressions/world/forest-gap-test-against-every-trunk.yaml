name: corridor-002goal at either end
bounds: {min: [-6, -16, 0], max: [66, 16, 10]}
start: {position: [-3, 0, 1.5], yaw_deg: 0}
goal: {position: [63, 0, 1.5], radius: 1.0}
max_time: 120
generators:
  - type: forest
    seed: 2021
    region: {min: [0, -15], max: [60, 15]}
    density: 5.0667           # 120 trunks in 1800 square or-left}
  - {type: box, center: [6.8026, -0.4018, 2.5], size: [8.2627, 0.2, 5], yaw_deg: -5.805, name: corridor-right}
