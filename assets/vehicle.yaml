# The quadrotor: about 1 kg, 0.31 m across (rotor tip to tip), thrust-to-weight 2.5.
# The paper's group flew a 30.6 cm vehicle. SI units; angles in degrees.
mass: 1.0                     # kg
inertia: [0.0049, 0.0049, 0.0088]   # principal moments, kg m^2
arm_length: 0.09              # centre of mass to rotor axis, m
rotor_radius: 0.0635          # 5-inch propellers
body_size_xy: 0.10            # central body, m (collision hull: body + four rotor discs)
body_height: 0.05
rotor_height: 0.015           # rotor disc thickness in the hull, m
rotor_z: 0.03                 # rotor plane above the centre of mass, m
thrust_to_weight: 2.5         # sets the thrust coefficient with max_rotor_speed
max_rotor_speed: 2500         # rad/s (saturation)
min_rotor_speed: 80           # rad/s (idle)
drag_torque_ratio: 0.016      # rotor drag torque / thrust, m
motor_time_constant: 0.02     # first-order motor response, s
linear_drag: [0.25, 0.25, 0.35]   # N per m/s along body x, y, z
physics_rate_hz: 250          # fixed physics and control step
control:
  kp_pos: 8.0                 # 1/s^2
  kv_vel: 5.5                 # 1/s
  att_bandwidth: 20.0         # roll/pitch, rad/s
  yaw_bandwidth: 6.0          # rad/s
  att_damping: 0.9
  max_tilt_deg: 55
  max_speed: 8.0              # envelope on any velocity command, m/s
  max_accel_xy: 4.0           # velocity-mode horizontal acceleration limit, m/s^2
  max_accel_z: 3.0            # m/s^2
  velocity_time_constant: 0.25   # s
  max_yaw_rate_deg: 170       # envelope on any yaw-rate command
  leash: 0.6                  # m
teleop:                       # full stick deflection (the paper's group's teleop setup)
  forward_speed: 2.0          # m/s
  lateral_speed: 2.0
  vertical_speed: 1.0
  yaw_rate_deg: 43            # 0.75 rad/s
