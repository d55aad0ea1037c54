 [-10, -10, 0], mxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxax,  :[0110, 5]}
start: {position: [-9, 0, 1], yaw_deg: 0}
goal: {position: [9, 0, 1], radius: 0.5height: 5, mname: dense
bounds: {min: [-10, -10, 0], mxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxax: [10, 10, 5]}
start: {position: [-9, 0, 1], yaw_deg: 0}
goal: {position: [9, 0, 1], radius: 0.5height: 5, min_gap: 0}
