type: timeline
description: "skystop falsify case hidden-0011-09 (family hidden)"
commands:
  - {t: 0, forward: 0.582373, left: -0.1413, up: 0, yaw_rate_deg: 0}
  - {t: 2.7929, forward: 0.002322, left: 0.00712, up: 0, yaw_rate_deg: 0}
