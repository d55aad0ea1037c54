# Written by `skystop params --write`; every key is optional, these are the defaults.
# The safety module: the paper's monitor (C_stop = w1 |r| - w2 |v| + w3 acos(proj), stop
# when C_stop < beta), the escape search, the stop planner, the hand-back rule and the
# limiter baseline. SI units; beta and the angle term in radians (the paper's units).
# Derived from the vehicle (not set here): vehicle_radius, max_thrust_accel,
# min_thrust_accel, max_tilt, gravity (`skystop params` says how).

# --- Monitor: C_stop = w1 |r| - w2 |v| + w3 acos(proj); stop when any C_stop < beta ---
w1: 0.6                       # 1/m: C_stop weight of the distance |r| to an observed point (paper)
w2: 0.4                       # s/m: C_stop weight of the speed |v| (paper)
w3: 1.2                       # 1/rad: C_stop weight of the angle acos(proj) (paper)
beta: 0.3                     # stop when C_stop < beta (paper)
speed_floor: 0.01             # m/s: below this speed C_stop and always-stop say nothing (the sweep still runs)
search_radius: 3              # m: cap on the monitor's query radius (the exact trigger bound below it)
k: 0                          # most points evaluated, nearest first; 0 = every point in the radius
always_stop_distance: 0.5     # m: a point ahead closer than this always stops
always_stop_min_proj: 0.5     # the always-stop rule looks at points with proj >= this
always_stop_min_speed: 0.3    # m/s: the always-stop rule needs at least this speed
always_stop_on_path_only: true # the always-stop rule counts only points on the swept path

# --- Swept-path trigger (ours, beside C_stop) and the hand-back rule ---
path_trigger: true            # also stop when the hull swept along the velocity would touch a point
path_decel: 5                 # m/s^2: deceleration the swept path's stopping distance assumes
path_reaction: 0.1            # s: distance lost before a stop bites = this x speed
path_buffer: 0.1              # m: added to the stopping distance (or path_buffer_time x speed if less)
path_buffer_time: 1           # s: see path_buffer
path_approach: 0.02           # m: a point counts when the path passes it this much closer than now
path_approach_ratio: 0.25     # ... or by this fraction of the path's length, when that is less
handback_horizon: 0.5         # s: the hand-back sweeps this much commanded motion beyond its stop
handback_resume_speed: true   # judge a hand-back command at the speed the stop interrupted
envelope_range: 5             # m: speed envelope: stopping distance + hull fits in this; 0 = none

# --- Escape grid, its cost C_escape = q_weight q - d_weight min(d, d_reference), and the strata ---
grid_spacing: 0.3             # m: spacing of escape-grid points
grid_decel: 5                 # m/s^2: nominal deceleration sizing the grid: |v|^2 / (2 grid_decel)
grid_margin: 1                # m: added to the grid's nominal stopping distance
grid_extent_max: 4            # m: cap on the grid's horizontal half-extent
grid_z_half_extent: 1         # m: the grid's vertical half-extent
grid_discard_behind: true     # drop grid points behind the vehicle
grid_behind_min_speed: 0.5    # m/s: below this speed no point is dropped for being behind
escape_q_weight: 0.7          # 1/m: C_escape weight of q, the distance to the velocity line
escape_d_weight: 0.3          # 1/m: C_escape weight of the clearance d (lowers the cost)
escape_d_reference: 1         # m: clearance beyond this earns nothing more
escape_f_weight: 0            # 1/m: C_escape weight of the free run ahead of the point; 0 = the paper's cost
escape_f_reference: 1.5       # m: a free run beyond this earns nothing more
stratum_samples: [10, 40, 30, 20] # samples drawn per cost-rank stratum, best first (paper)
stratum_fractions: [0.01, 0.09, 0.4, 0.5] # fraction of the ranked list in each stratum; sum 1 (paper)

# --- Stop trajectory: feasibility, collision checks, durations, fallback ---
a_max: 10                     # m/s^2: bound on |a| over a stop trajectory (paper)
j_max: 80                     # m/s^3: bound on |jerk| over a stop trajectory; 0 = none
collision_margin: 0.1         # m: added to the vehicle radius for every clearance check
check_spacing: 0.05           # m: arc length between collision-check samples
feasibility_samples: 100      # time samples for the |a|, jerk and thrust checks
duration_nominal_factor: 2    # T0 = this x |e - x| / |v|
duration_ratio: 1.3           # ratio between rungs of the duration ladder
duration_steps: 8             # rungs of the duration ladder
duration_refine: 0            # bisection steps below the first feasible rung; 0 = the rung
plan_from_jerk: false         # start stop polynomials from the estimated jerk (else zero jerk)
duration_min: 0.2             # s: shortest stop duration
duration_max: 5               # s: longest stop duration (at least duration_min)
fallback_duration_min: 0.2    # s: shortest straight-brake fallback
fallback_duration_max: 3      # s: longest straight-brake fallback (at least its min)
fallback_steps: 12            # fallback durations tried, geometric over [min, max]

# --- Hand-back ---
neutral_threshold: 0.1        # m/s: a command below this counts as centred sticks

# --- Limiter baseline (PX4 Collision Prevention style) and the sampling seed ---
limiter_max_accel: 5          # m/s^2: limiter's assumed braking deceleration
limiter_max_jerk: 20          # m/s^3: limiter's assumed braking jerk
limiter_delay: 0.2            # s: distance lost to delay = this x approach speed
limiter_extra_distance: 0.3   # m: kept beyond the vehicle radius + collision_margin
limiter_range: 3              # m: largest obstacle distance the limiter considers
limiter_azimuth_bins: 72      # horizontal direction bins (PX4: 72)
limiter_slab_half_height: 0.5 # m: |dz| up to this counts as a horizontal obstacle
limiter_column_radius: 0.3    # m: horizontal distance up to this counts as above or below
seed: 0                       # seeds the stratified sampling (mixed with the stop's index)
