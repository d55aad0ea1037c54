type: timeline
description: "skystop falsify case cluster-0012-12 (family cluster)"
commands:
  - {t: 0, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 2.0257, forward: -0.001458, left: 0.005934, up: 0, yaw_rate_deg: 0.3501}
