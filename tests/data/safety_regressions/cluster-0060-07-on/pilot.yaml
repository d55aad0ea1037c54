type: timeline
description: "skystop falsify case cluster-0060-07 (family cluster)"
commands:
  - {t: 0, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 1.5367, forward: 0, left: -0.0659, up: 0, yaw_rate_deg: 3.7748}
