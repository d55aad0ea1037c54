type: timeline
description: "skystop falsify case pole-0001-00 (family pole)"
commands:
  - {t: 0, forward: -2.1964, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 2.2745, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 3.6199, forward: -0.1787, left: 0, up: 0, yaw_rate_deg: 0}
