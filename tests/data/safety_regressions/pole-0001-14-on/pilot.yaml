type: timeline
description: "skystop falsify case pole-0001-14 (family pole)"
commands:
  - {t: 0, forward: 0.006689, left: -0.004572, up: 0, yaw_rate_deg: 0.4642}
