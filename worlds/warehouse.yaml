# A warehouse like the paper's (44.81 x 22.17 x 11 m in the parent work): three rows of
# shelving with aisles and cross aisles, pillars, walls and ceiling, pallets, and one
# collapsed shelf. The route is where a person would fly: the bottom aisle, the first cross
# aisle, under the collapsed shelf along the middle aisle, the second cross aisle, the top
# aisle to the goal (used by the operator model; an extension of the world format).
name: warehouse
description: three shelving rows, pillars, pallets and a collapsed shelf in 45 x 22 x 11 m
bounds: {min: [0, 0, 0], max: [45, 22, 11]}
start: {position: [2.5, 3.0, 1.5], yaw_deg: 0}
goal: {position: [43.0, 19.5, 1.5], radius: 1.0}
max_time: 120
route: [[16.5, 3.0, 1.5], [18.8, 4.4, 1.5], [19.0, 7.4, 1.5], [21.0, 8.5, 1.5], [31.0, 8.5, 1.5],
        [33.0, 9.8, 1.5], [33.0, 17.3, 1.5], [35.0, 19.0, 1.5]]
obstacles:
  # outer walls (0.3 m thick) and the ceiling, inside the bounds
  - {type: box, center: [22.5, 0.15, 5.35], size: [45, 0.3, 10.7], tag: wall}
  - {type: box, center: [22.5, 21.85, 5.35], size: [45, 0.3, 10.7], tag: wall}
  - {type: box, center: [0.15, 11, 5.35], size: [0.3, 21.4, 10.7], tag: wall}
  - {type: box, center: [44.85, 11, 5.35], size: [0.3, 21.4, 10.7], tag: wall}
  - {type: box, center: [22.5, 11, 10.85], size: [45, 22, 0.3], tag: ceiling}
  # three rows of shelving along x, 1.6 m deep, 5 m tall; cross aisles (3 m) at x 17.5-20.5 and 31.5-34.5
  - {type: box, center: [11.25, 6, 2.5], size: [12.5, 1.6, 5], tag: shelf}
  - {type: box, center: [26, 6, 2.5], size: [11, 1.6, 5], tag: shelf}
  - {type: box, center: [37.25, 6, 2.5], size: [5.5, 1.6, 5], tag: shelf}
  - {type: box, center: [11.25, 11, 2.5], size: [12.5, 1.6, 5], tag: shelf}
  - {type: box, center: [26, 11, 2.5], size: [11, 1.6, 5], tag: shelf}
  - {type: box, center: [37.25, 11, 2.5], size: [5.5, 1.6, 5], tag: shelf}
  - {type: box, center: [11.25, 16, 2.5], size: [12.5, 1.6, 5], tag: shelf}
  - {type: box, center: [26, 16, 2.5], size: [11, 1.6, 5], tag: shelf}
  - {type: box, center: [37.25, 16, 2.5], size: [5.5, 1.6, 5], tag: shelf}
  # the collapsed shelf: fallen across the middle aisle, resting on the racks, its
  # underside 2.1 m up: 0.6 m of clearance above a vehicle flying at 1.5 m
  - {type: box, center: [26, 8.5, 2.45], size: [1.2, 3.6, 0.7], tag: collapsed, yaw_deg: 10}
  # structural pillars
  - {type: cylinder, base: [12, 2.4, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [26, 2, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [38, 3.2, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [12, 19.6, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [26, 19.8, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [39, 18.6, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [3.5, 8.5, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [3.5, 13.5, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [42, 8.5, 0], radius: 0.25, height: 10.7, tag: pillar}
  - {type: cylinder, base: [42, 13.5, 0], radius: 0.25, height: 10.7, tag: pillar}
  # pallets and stacked boxes in the aisles
  - {type: box, center: [9, 4.3, 0.5], size: [1.2, 1, 1], tag: box}
  - {type: box, center: [15.5, 1.1, 0.75], size: [1.2, 1.2, 1.5], tag: box}
  - {type: box, center: [22.5, 7.4, 0.6], size: [1, 1, 1.2], tag: box}
  - {type: box, center: [29.5, 9.7, 0.5], size: [1.2, 0.8, 1], tag: box}
  - {type: box, center: [36.5, 18, 0.9], size: [1.2, 1.2, 1.8], tag: box}
  - {type: box, center: [37.2, 20.6, 0.5], size: [1, 1, 1], tag: box}
  - {type: box, center: [33, 13.6, 0.4], size: [0.8, 0.6, 0.8], tag: box}
  - {type: box, center: [41, 5, 1], size: [1.2, 1.2, 2], tag: box}
  - {type: box, center: [7, 19.5, 0.6], size: [1.2, 1, 1.2], tag: box}
