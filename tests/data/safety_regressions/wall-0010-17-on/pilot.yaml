type: timeline
description: "skystop falsify case wall-0010-17 (family wall)"
commands:
  - {t: 0, forward: -2.0164, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 1.8045, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 2.7431, forward: -0.281, left: 0, up: 0, yaw_rate_deg: 0}
