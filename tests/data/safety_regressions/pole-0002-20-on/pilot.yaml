type: timeline
description: "skystop falsify case pole-0002-20 (family pole)"
commands:
  - {t: 0, forward: 1.3998, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 2.646, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 4.1815, forward: 0.2979, left: 0, up: 0, yaw_rate_deg: 0}
