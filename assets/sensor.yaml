# Written by `skystop params --write`; every key is optional, these are the defaults.
# The simulated range sensor: an omnidirectional scanner, rays spread evenly over the whole
# sphere, rotated randomly about z each scan so that coverage fills in.
rays: 2000                    # rays per scan, on a Fibonacci sphere
elevation_min_deg: -90        # deg: rays below this elevation are dropped
elevation_max_deg: 90         # deg: rays above this elevation are dropped (above elevation_min_deg)
range: 10                     # m: maximum range
min_range: 0.05               # m: returns closer than this are discarded (below range)
rate_hz: 10                   # Hz: scans per second (at most the control rate)
range_noise: 0.01             # m: standard deviation of the range error
dropout: 0.01                 # probability that a ray returns nothing
map_resolution: 0.1           # m: observed-map cell edge
carve_range: 5                # m: free space is carved along rays up to here
eager_octree: false           # update the OctoMap at every scan (slow) instead of on demand
