type: timeline
description: "skystop falsify case corridor-0022-03 (family corridor)"
commands:
  - {t: 0, forward: 0, left: -3.747, up: 0, yaw_rate_deg: 0}
  - {t: 2.1767, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 3.063, forward: 0, left: -0.1204, up: 0, yaw_rate_deg: 0}
