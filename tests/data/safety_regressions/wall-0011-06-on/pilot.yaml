type: timeline
description: "skystop falsify case wall-0011-06 (family wall)"
commands:
  - {t: 0, forward: 0.1132, left: 0, up: 0, yaw_rate_deg: 0}
