# Written by `skystop params --write`; every key is optional, these are the defaults.
# The built-in human-like operator model (`--pilot operator`): goal-seeking, aggressive,
# notices obstacles late and dodges them imperfectly, reacts after a delay, noisy sticks,
# per-seed variation. Calibrated so that with no safety help it fails most trials in both
# arenas (the paper's operators: 20 % success unassisted); see docs/design.md.
type: operator
speed: 2                      # m/s: cruise speed (capped at full stick forward)
reaction_time: 0.25           # s: delay from what it sees to its sticks
lookahead: 2.2                # m: how far ahead it notices obstacles (mean)
lookahead_spread: 0.5         # m: per-seed variation of lookahead (uniform +-)
margin: 0.12                  # m: clearance it aims for beyond the vehicle's radius (mean)
margin_spread: 0.1            # m: per-seed variation of margin (uniform +-)
dodge_gain: 1.5               # m/s: lateral stick at full urgency
yaw_gain: 1.5                 # 1/s: yaw rate per radian of heading error
stick_noise: 0.55             # m/s: correlated stick noise on the lateral stick (forward and yaw: times noise_forward_scale, noise_yaw_scale)
noise_time: 0.6               # s: correlation time of the stick noise
caution_after_stop: 1         # speed factor for caution_time after a stop (1: none)
caution_time: 4               # s: see caution_after_stop
commit_time: 1.5              # s: time it keeps its escape heading after a hand-back
turn_anticipation: 2.5        # m: distance before a route point where it slows for the turn

# --- Behaviour constants (not calibrated; each has a unit test) ---
think_period: 0.04            # s: time between decisions (25 Hz)
climb_gain: 1.2               # 1/s: vertical stick per metre below the target height
route_reach: 1                # m: horizontal distance at which a route point counts as passed
lookahead_min: 0.5            # m: floor of the per-seed lookahead
speed_factor_min: 0.92        # per-seed cruise speed factor, drawn in [min, max]
speed_factor_max: 1.05        # see speed_factor_min
moving_speed: 0.3             # m/s: above this it dodges along its motion, below along its heading
dodge_probe_start: 0.3        # m: dodging: first probe point along the motion
dodge_probe_step: 0.2         # m: dodging: distance between probe points
dodge_probe_near: 0.7         # m: dodging: first side probe beside the blocked point
dodge_probe_far: 1.4          # m: dodging: second side probe
dodge_heading_bias: 0.4       # rad: dodging: heading towards the free side at full urgency
dodge_side_probe: 0.5         # m: dodging: distance to the dodge side where it checks its own room
dodge_room_scale: 0.5         # m: dodging: room beyond its margin for a full lateral stick
recovery_yaw_boost: 2         # after a stop: yaw gain factor while held
recovery_align: 0.12          # rad: after a stop: heading error that counts as aligned
recovery_speed_fraction: 0.5  # after a stop: fraction of speed pushed along the escape heading
recovery_give_up: 1.5         # s: after a stop: aligned but still held this long, it looks elsewhere
recovery_search_step: 15      # deg: after a stop: angle between the headings it considers
recovery_search_steps: 12     # after a stop: headings considered each side of the target direction
recovery_extra_clearance: 0.15 # m: after a stop: clearance beyond its margin a heading must show
recovery_turnaround_step: 0.5 # rad: after a stop, nothing clear: turn around, this much off per retry
turn_speed_floor: 0.35        # lowest speed factor for a large heading error
route_turn_min_speed: 0.5     # m/s: speed at the sharpest route turn
route_turn_slowdown: 0.6      # speed cut at a right-angle route turn (fraction)
goal_approach_speed: 0.3      # m/s: speed at the goal (speed <= this + gain x distance)
goal_approach_gain: 0.8       # 1/s: see goal_approach_speed
goal_focus_distance: 3        # m: from the goal, where it starts to steady the sticks
goal_drift_gain: 1.2          # 1/s: lateral stick against sideways drift near the goal
noise_forward_scale: 0.5      # forward stick noise, as a fraction of stick_noise
noise_yaw_scale: 0.5          # 1/m: yaw stick noise: rad/s per m/s of stick_noise
