type: timeline
description: "skystop falsify case deadend-0031-17 (family deadend)"
commands:
  - {t: 0, forward: 2.7616, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 2.9827, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 4.2822, forward: 0.2127, left: 0, up: 0, yaw_rate_deg: 0}
