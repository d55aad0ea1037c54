# Written by `skystop params --write`; every key is optional, these are the defaults.
# The quadrotor: about 1 kg, 0.31 m across (rotor tip to tip), thrust-to-weight 2.5.
# The paper's group flew a 30.6 cm vehicle. SI units; angles in degrees.
mass: 1                       # kg: vehicle mass
inertia: [0.0049, 0.0049, 0.0088] # kg m^2: principal moments of inertia (x, y, z)
arm_length: 0.09              # m: centre of mass to rotor axis
rotor_radius: 0.0635          # m: propeller radius
body_size_xy: 0.1             # m: edge of the central body (collision hull: body + rotor discs)
body_height: 0.05             # m: height of the central body
rotor_height: 0.015           # m: rotor disc thickness in the collision hull
rotor_z: 0.03                 # m: rotor plane above the centre of mass
thrust_to_weight: 2.5         # all rotors' thrust at max_rotor_speed over weight
max_rotor_speed: 2500         # rad/s: rotor speed at saturation
min_rotor_speed: 80           # rad/s: idle rotor speed (below max_rotor_speed)
drag_torque_ratio: 0.016      # m: rotor drag torque over thrust
motor_time_constant: 0.02     # s: first-order motor response
linear_drag: [0.25, 0.25, 0.35] # N s/m: air drag per m/s along body x, y, z
physics_rate_hz: 250          # Hz: fixed physics and control rate
control:
  kp_pos: 8                   # 1/s^2: position gain
  kv_vel: 5.5                 # 1/s: velocity gain
  att_bandwidth: 20           # rad/s: roll and pitch natural frequency
  yaw_bandwidth: 6            # rad/s: yaw natural frequency
  att_damping: 0.9            # attitude damping ratio
  max_tilt_deg: 55            # deg: thrust tilt limit
  max_speed: 8                # m/s: envelope on any velocity command
  max_accel_xy: 4             # m/s^2: velocity-mode horizontal acceleration limit
  max_accel_z: 3              # m/s^2: velocity-mode vertical acceleration limit
  velocity_time_constant: 0.25 # s: velocity-mode reference lag
  max_yaw_rate_deg: 170       # deg/s: envelope on any yaw-rate command
  leash: 0.6                  # m: largest position-reference lead in velocity mode
teleop:
  forward_speed: 2            # m/s: full stick forward
  lateral_speed: 2            # m/s: full stick sideways
  vertical_speed: 1           # m/s: full stick up or down
  yaw_rate_deg: 43            # deg/s: full yaw stick
