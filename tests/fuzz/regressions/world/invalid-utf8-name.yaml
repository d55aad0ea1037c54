name: "bad ÿþ utf8"
bounds: {min: [-5, -5, 0], max: [5, 5, 3]}
start: {position: [-4, 0, 1], yaw_deg: 0}
goal: {position: [4, 0, 1], radius: 0.5}
