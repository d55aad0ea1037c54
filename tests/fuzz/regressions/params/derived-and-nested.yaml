vehicle_radius: 9
control: {kp_pos: [1, 2]}
