# The built-in human-like operator model (`--pilot operator`): goal-seeking, aggressive,
# notices obstacles late and dodges them imperfectly, reacts after a delay, noisy sticks,
# per-seed variation. Calibrated so that with no safety help it fails most trials in both
# arenas (the paper's operators: 20 % success unassisted); see the README. Every field is
# optional; these are the defaults (engine/pilots.h documents each one).
type: operator
speed: 2.0              # cruise speed, m/s (full stick in the paper's teleop setup)
reaction_time: 0.25     # s from what it sees to its sticks
lookahead: 2.2          # m: how far ahead it notices obstacles (mean)
lookahead_spread: 0.5   # m, per-seed variation (uniform +-)
margin: 0.12            # m of clearance it aims for beyond the vehicle's radius (mean)
margin_spread: 0.1      # m, per-seed variation
dodge_gain: 1.5         # lateral stick at full urgency, m/s
yaw_gain: 1.5           # yaw rate per radian of heading error, 1/s
stick_noise: 0.55       # m/s (0.5 x that in rad/s on yaw), correlated noise
noise_time: 0.6         # s, correlation time of the noise
caution_after_stop: 1.0 # speed factor for a while after a stop (1: none; the paper: "normal flight is resumed")
caution_time: 4.0       # s
commit_time: 1.5        # s it keeps its escape heading after a hand-back
turn_anticipation: 2.5  # m before a route point where it slows for the turn
