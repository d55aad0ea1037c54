# Written by `skystop params --write`; every key is optional, these are the defaults.
# The built-in human-like operator model (`--pilot operator`): goal-seeking, aggressive,
# notices obstacles late and dodges them imperfectly, reacts after a delay, noisy sticks,
# per-seed variation. Calibrated so that with no safety help it fails most trials in both
# arenas (the paper's operators: 20 % success unassisted); see the README.
type: operator
speed: 2                      # m/s: cruise speed (capped at full stick forward)
reaction_time: 0.25           # s: delay from what it sees to its sticks
lookahead: 2.2                # m: how far ahead it notices obstacles (mean)
lookahead_spread: 0.5         # m: per-seed variation of lookahead (uniform +-)
margin: 0.12                  # m: clearance it aims for beyond the vehicle's radius (mean)
margin_spread: 0.1            # m: per-seed variation of margin (uniform +-)
dodge_gain: 1.5               # m/s: lateral stick at full urgency
yaw_gain: 1.5                 # 1/s: yaw rate per radian of heading error
stick_noise: 0.55             # m/s: correlated stick noise (0.5 x that in rad/s on yaw)
noise_time: 0.6               # s: correlation time of the stick noise
caution_after_stop: 1         # speed factor for caution_time after a stop (1: none)
caution_time: 4               # s: see caution_after_stop
commit_time: 1.5              # s: time it keeps its escape heading after a hand-back
turn_anticipation: 2.5        # m: distance before a route point where it slows for the turn
