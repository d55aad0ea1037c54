# The simulated range sensor: an omnidirectional scanner, rays spread evenly over the whole
# sphere (every direction the operator can command is covered: forward, sideways, back, up,
# down), rotated randomly about z each scan so that coverage fills in.
rays: 2000                 # rays per scan (about 4.5 degrees apart)
elevation_min_deg: -90
elevation_max_deg: 90
range: 10.0                # m
min_range: 0.05            # m
rate_hz: 10                # scans per second
range_noise: 0.01          # standard deviation, m
dropout: 0.01              # probability that a ray returns nothing
map_resolution: 0.1        # observed-map cell, m
carve_range: 5.0           # free space is carved up to here (m): beyond every escape point (<= 4 m)
eager_octree: false        # true: update the OctoMap at every scan (slow); false: on demand
