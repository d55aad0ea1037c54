# A random forest like the paper's parent work: about 120 trunks of varying height in a
# 60 x 30 x 10 m volume, start and goal at either end. The trial's --seed is mixed into the
# generator's seed, so trial i of an experiment flies its own forest (the same one with and
# without the monitor).
name: forest
description: 120 trunks in 60 x 30 m, start and goal at either end
bounds: {min: [-6, -16, 0], max: [66, 16, 10]}
start: {position: [-3, 0, 1.5], yaw_deg: 0}
goal: {position: [63, 0, 1.5], radius: 1.0}
max_time: 120
generators:
  - type: forest
    seed: 2021
    region: {min: [0, -15], max: [60, 15]}
    density: 0.0667           # 120 trunks in 1800 square metres
    radius: [0.15, 0.35]      # trunk radius range, m
    height: [3.0, 10.0]       # varying heights, m
    min_gap: 1.0              # free gap between trunk surfaces, m
