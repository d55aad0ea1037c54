# The arena of the first-flight tutorial of `skystop play` (app/game/tutorial.cpp; not a
# built-in world: the start screen does not cycle it): an open hall with one
# wall 5 m ahead of the start, wide enough that flying at it gets you stopped, with room to
# back off or slip past at either side.
name: tutorial
description: the first-flight tutorial, an open hall with one wall ahead
bounds: {min: [0, 0, 0], max: [20, 12, 5]}
start: {position: [3, 6, 1.5], yaw_deg: 0}
goal: {position: [17, 6, 1.5], radius: 1.0}
max_time: 600
obstacles:
  - {type: box, center: [8.5, 6, 2.5], size: [0.4, 6, 5], tag: wall}
