type: timeline
description: "skystop falsify case cluster-0012-06 (family cluster)"
commands:
  - {t: 0, forward: 0.008113, left: -0.019085, up: 0, yaw_rate_deg: 0}
  - {t: 0.619, forward: 0.004716, left: -0.012283, up: 0, yaw_rate_deg: 0}
