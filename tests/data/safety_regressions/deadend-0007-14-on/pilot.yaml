type: timeline
description: "skystop falsify case deadend-0007-14 (family deadend)"
commands:
  - {t: 0, forward: 0.004443, left: -0.005441, up: 0, yaw_rate_deg: 0.4025}
