# A thicket: the clutter where a straight brake is at its worst (issue: "where escape points
# earn their keep"). 0.35 trunks per square metre, thin trunks 0.12-0.25 m in radius with at
# least 0.7 m free between surfaces (the vehicle is 0.31 m across), in a 30 x 14 m patch flown
# end to end. The trial's --seed is mixed into the generator's seed, as in the forest.
name: thicket
description: 147 thin trunks in 30 x 14 m (0.35 per square metre), start and goal at either end
bounds: {min: [-5, -9, 0], max: [35, 9, 8]}
start: {position: [-3, 0, 1.5], yaw_deg: 0}
goal: {position: [33, 0, 1.5], radius: 1.0}
max_time: 120
generators:
  - type: forest
    seed: 4242
    region: {min: [0, -7], max: [30, 7]}
    density: 0.35             # trunks per square metre
    radius: [0.12, 0.25]      # trunk radius range, m
    height: [4.0, 8.0]        # all above the flight altitude, m
    min_gap: 0.7              # free gap between trunk surfaces, m
