,ame: dense
bounds: {min: [-10, -10, 0], max: [10, 10, 5]}
staÿÿÿÿÿÿÿÿÿÿÿ? ÿÿaÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ9, 0, 1], yaw_deg: 0}
goal: {position: [3, 0, 1], radius: 0.5}
generators:
  - {type: forest, seed: : 5, min_gap: 0}
