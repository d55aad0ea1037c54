# skystop safety parameters (safety/params.h). Every key is optional; these are the
# defaults. Units: SI; beta and the monitor's angle term in radians (the paper's units).

# --- Monitor: C_stop = w1 |r| - w2 |v| + w3 acos(proj); stop when any C_stop < beta ---
w1: 0.6                     # weight of the distance to an observed obstacle point (paper)
w2: 0.4                     # weight of the speed (paper); slow flight near obstacles does not stop
w3: 1.2                     # weight of the angle between velocity and the point (paper)
beta: 0.3                   # stop threshold (paper)
speed_floor: 0.01           # m/s; below this nothing stops (direction undefined)
search_radius: 3.0          # m; cap on the monitor's query radius (exact trigger bound below it)
k: 0                        # max points evaluated, nearest first; 0 = all (floor would crowd k)
always_stop_distance: 0.5   # m; a point ahead closer than this always stops
always_stop_min_speed: 0.3  # m/s; below it the always-stop rule rests (slow flight near obstacles is C_stop's call)
always_stop_on_path_only: true  # only points on the swept path (within radius + margin of the velocity line)
always_stop_min_proj: 0.5   # covers points within 60 deg of the motion (cos 60); abeam is no collision course

# --- Swept-path trigger (ours, beside C_stop; safety/README.md) ---
path_trigger: true          # stop when the hull swept along v for the stopping distance would come within radius + margin of an observed point
path_decel: 5.0             # m/s^2; stopping distance = path_reaction v + v^2 / (2 path_decel) + path_buffer
path_reaction: 0.1          # s
path_buffer: 0.1            # m, or path_buffer_time x speed when less (drift sweeps what it travels)
path_buffer_time: 1.0       # s
path_approach: 0.02         # m; a point counts only when the path passes it this much closer than it is now
handback_resume_speed: true # judge a hand-back command at the speed the stop interrupted when more (the pilot flies on as before)
handback_horizon: 0.5       # s of commanded motion swept beyond its stopping distance before control is returned
envelope_range: 5.0         # m; commanded speed capped so stopping distance + radius + margin fits (the sensor's carve_range)

# --- Escape grid ---
grid_spacing: 0.3           # m between grid points
grid_decel: 5.0             # m/s^2; half-extent = v^2 / (2 grid_decel) + grid_margin
grid_margin: 1.0            # m added to that nominal stopping distance
grid_extent_max: 4.0        # m; cap on the horizontal half-extent
grid_z_half_extent: 1.0     # m; vertical half-extent
grid_discard_behind: true   # drop grid points behind the vehicle
grid_behind_min_speed: 0.5  # m/s; below it nothing is dropped for being behind
escape_q_weight: 0.7        # C_escape = 0.7 q - 0.3 min(d, d_ref): q = distance to velocity line
escape_d_weight: 0.3        # weight of the clearance d (lowers the cost)
escape_d_reference: 1.0     # m; clearance beyond this earns nothing more
escape_f_weight: 0.0        # ours: - 0.3 min(f, 1.5): f = free run ahead of the point along v (where the stop leaves the operator); 0 = the paper's cost
escape_f_reference: 1.5     # m; a free run beyond this earns nothing more

# --- Stratified sampling on cost rank (best first) ---
stratum_samples: [10, 40, 30, 20]            # quota per stratum (paper)
stratum_fractions: [0.01, 0.09, 0.40, 0.50]  # share of the ranked list per stratum; sum 1

# --- Stop trajectory ---
a_max: 10.0                 # m/s^2; bound on |a| over the whole trajectory (paper)
j_max: 80                   # m/s^3; bound on |jerk| over the whole trajectory (ours; 0 = none): how fast the thrust must turn
max_thrust_accel: 22.0725   # m/s^2; bound on |a + g e_z| (2.5 g thrust-to-weight x 0.9)
gravity: 9.81               # m/s^2
vehicle_radius: 0.155       # m (the vehicle is 0.31 m across)
collision_margin: 0.1       # m added to vehicle_radius for every clearance check
check_spacing: 0.05         # m of arc length between collision-check samples
feasibility_samples: 100    # uniform time samples for the acceleration and thrust checks
duration_nominal_factor: 2.0  # T0 = factor * |e - x| / |v|
duration_ratio: 1.3         # ladder T0 * ratio^(i - 2), i = 0 .. duration_steps - 1
duration_steps: 8           # ladder length; the first feasible rung brackets the shortest
duration_refine: 0          # bisection steps below it (the shortest feasible T); 0: the first rung. 5 let 5 of 2000 falsify cases collide: no tracking margin left
plan_from_jerk: false       # start stops from the estimated jerk (paper) or zero jerk (ours: the estimate is a noisy double difference)
duration_min: 0.2           # s
duration_max: 5.0           # s
fallback_duration_min: 0.2  # s; the goal-free fallback's geometric duration ladder
fallback_duration_max: 3.0  # s
fallback_steps: 12          # ladder length

# --- Hand-back after a stop ---
neutral_threshold: 0.1      # m/s; |v_cmd| below this counts as neutral sticks

# --- Limiter baseline (PX4 Collision Prevention style) ---
limiter_max_accel: 5.0      # m/s^2 of the assumed braking
limiter_max_jerk: 20.0      # m/s^3 of the assumed braking
limiter_delay: 0.2          # s; distance lost to delay = delay * approach speed
limiter_extra_distance: 0.3 # m kept beyond vehicle_radius + collision_margin
limiter_range: 3.0          # m; farthest obstacle considered
limiter_azimuth_bins: 72    # horizontal sectors (PX4: 72 of 5 deg)
limiter_slab_half_height: 0.5  # m; points within this height band are horizontal obstacles
limiter_column_radius: 0.3  # m; points within this horizontal radius are above/below

seed: 0                     # seeds the stratified sampling (mixed with the stop's index)
