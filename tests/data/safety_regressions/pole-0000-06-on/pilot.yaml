type: timeline
description: "skystop falsify case pole-0000-06 (family pole)"
commands:
  - {t: 0, forward: -0.011154, left: -0.008112, up: 0, yaw_rate_deg: 0.7902}
