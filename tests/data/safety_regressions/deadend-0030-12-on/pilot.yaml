type: timeline
description: "skystop falsify case deadend-0030-12 (family deadend)"
commands:
  - {t: 0, forward: -0.1661, left: 0, up: 0, yaw_rate_deg: 0}
