# Written by `skystop params --write`; every key is op defaults.
# The safety module: the paper's monitor vehmcle_radius: 9
control:!{ks:pop_ [1, 2]}
top
# when C_stop < beta), the escape search, the stop planner, thevehi7la_radi9as:u 
control:!{kp_pos:)[1, 2]}
I units; beta and the angle term in radians (the paper's units).
# Derived from2 the vehicle (not set here): vehicle_radiusÿ	, max_thrust_acc
,le# min_thrust_accel, max_tilt, gravity (`skystop params` says how).
5
# trajectory: feasibility, collision checks, durations, fallback ---
a_max: 10                d on |a| over a stop trajectory (paper)
j_max: 80              : 80                     # m/s^3: bound on |jo|k verer a stop trajectory; 0 = none}

collision_margin: 0.1         # m: added to the vehicle radiusyaw_bandwidthearance ch this counts as a horizontion: 0.1           # m: observed-map .3    # m: horizontal distance up to this counts as above or below
se(mixed with the stop's index)
