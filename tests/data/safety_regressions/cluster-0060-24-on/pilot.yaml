type: timeline
description: "skystop falsify case cluster-0060-24 (family cluster)"
commands:
  - {t: 0, forward: -1.5246, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 2.4356, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 3.3286, forward: -0.2074, left: 0, up: 0, yaw_rate_deg: 0}
