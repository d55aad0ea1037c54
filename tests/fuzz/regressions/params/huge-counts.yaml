grid_spacing: 1e-6
feasibility_samples: 2e9
limiter_azimuth_bins: 1e9
mass: 1e300
rays: -1
